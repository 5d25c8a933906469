<scene version="3.0.0">
    <!-- written by radiant (scene::Recipe::mitsuba_xml) -->
    <integrator type="path"><integer name="max_depth" value="65"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="70"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world"><lookat origin="3.2, 1.7, 3.9" target="1.2, 0.4, 1.6" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm"><integer name="width" value="256"/><integer name="height" value="192"/><rfilter type="gaussian"/></film>
    </sensor>
    <bsdf id="walls" type="diffuse"><rgb name="reflectance" value="0.7, 0.7, 0.7"/></bsdf>
    <bsdf id="light" type="diffuse"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
    <bsdf id="mirror" type="conductor"><string name="material" value="none"/><rgb name="specular_reflectance" value="0.9, 0.9, 0.9"/></bsdf>
    <bsdf id="floor" type="diffuse"><rgb name="reflectance" value="0.6, 0.55, 0.45"/></bsdf>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="2 0 0 2  0 0 -1 3  0 2 0 2  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 0 -1 4  0 1.5 0 1.5  2 0 0 2  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 -2 0 2  1.5 0 -0 1.5  0 0 1 0  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 2 0 2  1.5 0 0 1.5  0 0 -1 4  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 0 1 0  0.25 0 0 0.25  0 2 0 2  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 0 1 0  0.75 0 0 2.25  0 2 0 2  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 0 1 0  0.5 0 0 1  0 0.75 0 0.75  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 0 1 0  0.5 0 0 1  0 0.75 0 3.25  0 0 0 1"/></transform>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 2 0 2  0 0 1 0.001  2 0 0 2  0 0 0 1"/></transform>
        <ref id="floor"/>
    </shape>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="-2.98, 2.8, 2" target="0.01, 1, 2" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="135, 135, 135"/><float name="cutoff_angle" value="6"/><float name="beam_width" value="4.5"/>
    </emitter>
</scene>
