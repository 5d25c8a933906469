<?xml version="1.0"?>
<!-- radiant test corpus: a scene for Mitsuba 0.6 (camelCase names). -->
<scene version="0.6.0">
    <integrator type="path"><integer name="maxDepth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/><string name="fovAxis" value="y"/>
        <transform name="toWorld"><lookat origin="0.5, 0.5, 2.2" target="0.5, 0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="ldsampler"><integer name="sampleCount" value="8"/></sampler>
        <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/></film>
    </sensor>
    <shape type="ply">
        <string name="filename" value="../room_ascii.ply"/>
        <bsdf type="diffuse"><rgb name="diffuseReflectance" value="0.6, 0.6, 0.6"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="toWorld"><scale value="0.1"/><rotate x="1" angle="90"/><translate x="0.5" y="0.985" z="0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="12, 11, 9"/></emitter>
    </shape>
</scene>
