<scene version="3.0.0">
    <!-- written by radiant (scene::Recipe::mitsuba_xml) -->
    <integrator type="path"><integer name="max_depth" value="65"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="75"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world"><lookat origin="2, 1.5, 3.9" target="2, 0.7, 0.5" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm"><integer name="width" value="256"/><integer name="height" value="192"/><rfilter type="gaussian"/></film>
    </sensor>
    <bsdf id="walls" type="diffuse"><rgb name="reflectance" value="0.75, 0.75, 0.75"/></bsdf>
    <bsdf id="light" type="diffuse"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
    <bsdf id="pole" type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.6"/></bsdf>
    <shape type="cube">
        <transform name="to_world"><scale value="2, 1.5, 2"/><translate value="2, 1.5, 2"/></transform>
        <boolean name="flip_normals" value="true"/>
        <ref id="walls"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="2, 0, 1.6"/><point name="p1" value="2, 2.2, 1.6"/><float name="radius" value="0.06"/>
        <ref id="pole"/>
    </shape>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="2, 2.8, 3.6" target="2, 1.6, 0" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="12, 12, 12"/><float name="cutoff_angle" value="15"/><float name="beam_width" value="11"/>
    </emitter>
</scene>
