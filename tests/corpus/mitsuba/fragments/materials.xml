<scene version="3.0.0">
    <!-- Included by the corpus scenes: BSDFs they refer to by id. -->
    <bsdf type="diffuse" id="white"><rgb name="reflectance" value="$wall"/></bsdf>
    <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.65, 0.06, 0.05"/></bsdf>
    <bsdf type="twosided" id="green"><bsdf type="diffuse"><rgb name="reflectance" value="0.12, 0.45, 0.09"/></bsdf></bsdf>
    <bsdf type="conductor" id="metal"><string name="material" value="Al"/></bsdf>
    <bsdf type="dielectric" id="glass"><string name="int_ior" value="bk7"/></bsdf>
    <alias id="white" as="wall_material"/>
</scene>
