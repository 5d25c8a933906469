<scene version="3.0.0">
    <!-- radiant test corpus: plugins radiant cannot render, left out with warnings. -->
    <default name="spp" value="8"/>
    <default name="wall" value="0.75"/>
    <default name="lamp" value="12, 11, 9"/>
    <path value="meshes"/>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0.5, 0.5, 2.2" target="0.5, 0.5, 0" up="0, 1, 0"/></transform>
        <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/></film>
    </sensor>
    <include filename="fragments/materials.xml"/>
    <shape type="serialized"><string name="filename" value="meshes.serialized"/><ref id="white"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.1"/><rotate x="1" angle="90"/><translate x="0.5" y="0.985" z="0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="$lamp"/></emitter>
    </shape>
    <shape type="linearcurve"><string name="filename" value="hair.txt"/></shape>
    <shape type="sphere"><float name="radius" value="0.1"/><bsdf type="hair"/></shape>
    <emitter type="projector"><float name="fov" value="20"/></emitter>
    <medium type="homogeneous" id="fog"/>
</scene>
