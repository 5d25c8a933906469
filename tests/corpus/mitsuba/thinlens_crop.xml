<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <!-- radiant test corpus: parameters, search paths, includes, references. -->
    <default name="spp" value="16"/>
    <default name="wall" value="0.75"/>
    <default name="lamp" value="12, 11, 9"/>
    <path value="meshes"/>
    <integrator type="path"><integer name="max_depth" value="8"/></integrator>
    <sensor type="thinlens">
        <float name="fov" value="50"/><string name="fov_axis" value="diagonal"/>
        <float name="aperture_radius" value="0.02"/><float name="focus_distance" value="1.9"/>
        <transform name="to_world"><lookat origin="0.5, 0.5, 2.3" target="0.5, 0.45, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/>
            <integer name="crop_offset_x" value="16"/><integer name="crop_offset_y" value="8"/>
            <integer name="crop_width" value="32"/><integer name="crop_height" value="32"/>
            <rfilter type="mitchell"/></film>
    </sensor>
    <include filename="fragments/materials.xml"/>
    <include filename="fragments/room.xml"/>
</scene>
