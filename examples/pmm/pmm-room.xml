<scene version="3.0.0">
    <!-- written by radiant (scene::Recipe::mitsuba_xml) -->
    <integrator type="path"><integer name="max_depth" value="65"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="70"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world"><lookat origin="5.6, 1.8, 4.8" target="2, 0.7, 2" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
        <film type="hdrfilm"><integer name="width" value="320"/><integer name="height" value="180"/><rfilter type="gaussian"/></film>
    </sensor>
    <bsdf id="walls" type="diffuse"><rgb name="reflectance" value="0.7, 0.7, 0.68"/></bsdf>
    <bsdf id="light" type="diffuse"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
    <bsdf id="mirror" type="conductor"><string name="material" value="none"/><rgb name="specular_reflectance" value="0.9, 0.9, 0.9"/></bsdf>
    <bsdf id="chrome" type="conductor"><string name="material" value="none"/><rgb name="specular_reflectance" value="0.85, 0.85, 0.8"/></bsdf>
    <bsdf id="glass" type="dielectric"><float name="int_ior" value="1.5"/><float name="ext_ior" value="1"/></bsdf>
    <bsdf id="box" type="diffuse"><rgb name="reflectance" value="0.7, 0.25, 0.2"/></bsdf>
    <bsdf id="sticks" type="diffuse"><rgb name="reflectance" value="0.75, 0.7, 0.4"/></bsdf>
    <bsdf id="floor" type="diffuse"><rgb name="reflectance" value="0.45, 0.45, 0.5"/></bsdf>
    <shape type="cube">
        <transform name="to_world"><scale value="3, 1.5, 2.5"/><translate value="3, 1.5, 2.5"/></transform>
        <boolean name="flip_normals" value="true"/>
        <ref id="walls"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 3 0 3  0 0 1 0.001  2.5 0 0 2.5  0 0 0 1"/></transform>
        <ref id="floor"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0.3 0 0 3  0 0 -0.9999999999999999 2.99  0 0.3 0 2.5  0 0 0 1"/></transform>
        <ref id="light"/>
        <emitter type="area"><rgb name="radiance" value="25, 25, 25"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><matrix value="0 0 1 0.01  0.6 0 0 1.4  0 0.75 0 2.25  0 0 0 1"/></transform>
        <ref id="mirror"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="3.9, 0.4, 1.4"/><float name="radius" value="0.4"/>
        <ref id="chrome"/>
    </shape>
    <shape type="sphere">
        <point name="center" value="2, 0.36, 1.6"/><float name="radius" value="0.35"/>
        <ref id="glass"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.3999999999999999, 0.4, 0.40000000000000013"/><translate value="4.699999999999999, 0.4, 3.2"/></transform>
        <ref id="box"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0, 3"/><point name="p1" value="1.7, 0, 3"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0, 3"/><point name="p1" value="1, 0.9, 3"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0, 3"/><point name="p1" value="1, 0, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0, 3.7"/><point name="p1" value="1.7, 0, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0, 3.7"/><point name="p1" value="1, 0.9, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0.9, 3"/><point name="p1" value="1, 0.9, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0.9, 3"/><point name="p1" value="1.7, 0.9, 3"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1.7, 0, 3"/><point name="p1" value="1.7, 0.9, 3"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1.7, 0, 3"/><point name="p1" value="1.7, 0, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1, 0.9, 3.7"/><point name="p1" value="1.7, 0.9, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1.7, 0, 3.7"/><point name="p1" value="1.7, 0.9, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" value="1.7, 0.9, 3"/><point name="p1" value="1.7, 0.9, 3.7"/><float name="radius" value="0.03"/>
        <ref id="sticks"/>
    </shape>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="4.6, 2.85, 2.25" target="0.01, 1.4, 2.25" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="60, 60, 60"/><float name="cutoff_angle" value="8"/><float name="beam_width" value="6"/>
    </emitter>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="2.6, 2.9, 2.2" target="2, 0.36, 1.6" up="0, 0, 1"/></transform>
        <rgb name="intensity" value="40, 36, 28"/><float name="cutoff_angle" value="12"/><float name="beam_width" value="9"/>
    </emitter>
</scene>
