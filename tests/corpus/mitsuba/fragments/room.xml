<scene version="3.0.0">
    <!-- The room and its objects, shared by the corpus's Mitsuba scenes. -->
    <shape type="serialized" id="room">
        <string name="filename" value="meshes.serialized"/>
        <integer name="shape_index" value="0"/>
        <ref id="wall_material"/>
    </shape>
    <shape type="ply" id="room_ply_copy">
        <string name="filename" value="../../room_le.ply"/>
        <transform name="to_world"><scale value="0.2"/><translate x="0.05" y="0.01" z="0.05"/></transform>
        <ref id="red"/>
    </shape>
    <shape type="obj" id="wedge">
        <string name="filename" value="wedge.obj"/>
        <transform name="to_world"><translate x="0.25" y="0" z="0.55"/></transform>
        <ref id="green"/>
    </shape>
    <shape type="rectangle" id="lamp">
        <transform name="to_world"><scale value="0.1"/><rotate x="1" angle="90"/><translate x="0.5" y="0.985" z="0.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
        <emitter type="area"><rgb name="radiance" value="$lamp"/></emitter>
    </shape>
    <shape type="sphere"><point name="center" x="0.3" y="0.12" z="0.3"/><float name="radius" value="0.12"/><ref id="metal"/></shape>
    <shape type="cylinder">
        <point name="p0" x="0.85" y="0" z="0.8"/><point name="p1" x="0.85" y="0.3" z="0.8"/>
        <float name="radius" value="0.06"/><ref id="white"/>
    </shape>
    <shape type="disk"><transform name="to_world"><scale value="0.06"/><rotate x="1" angle="-90"/><translate x="0.85" y="0.3" z="0.8"/></transform><ref id="red"/></shape>
    <shape type="cube" id="pedestal"><transform name="to_world"><scale x="0.08" y="0.05" z="0.08"/><translate x="0.68" y="0.45" z="0.42"/></transform><ref id="glass"/></shape>
    <shape type="shapegroup" id="post">
        <shape type="cube"><transform name="to_world"><scale x="0.01" y="0.1" z="0.01"/><translate y="0.1"/></transform><ref id="white"/></shape>
    </shape>
    <shape type="instance"><ref id="post"/><transform name="to_world"><translate x="0.15" z="0.15"/></transform></shape>
    <shape type="instance"><ref id="post"/><transform name="to_world"><translate x="0.9" z="0.15"/></transform></shape>
    <emitter type="point"><point name="position" x="0.2" y="0.8" z="0.7"/><rgb name="intensity" value="0.05"/></emitter>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="0.9, 0.9, 0.9" target="0.3, 0.12, 0.3"/></transform>
        <rgb name="intensity" value="0.4"/><float name="cutoff_angle" value="15"/>
    </emitter>
</scene>
