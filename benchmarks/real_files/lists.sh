#!/bin/bash
# Writes /tmp/real/list_xml.txt (files with a <scene> root, not under
# include/) and /tmp/real/list_mesh.txt (OBJ, PLY but 3 of the 441 lego
# bricks, serialized, glTF, STL) from the files extract.py wrote.
cd /tmp/real/src || exit 1
for f in $(find . -iname '*.xml' | grep -v '/include/'); do
  head -c 2000 "$f" | grep -q '<scene' && echo "$f"
done > /tmp/real/list_xml.txt
(find . -iname '*.obj'; find . -iname '*.ply' | grep -v lego/meshes
 find . -iname '*.ply' | grep lego/meshes | sort | head -3; find . -iname '*.serialized'
 find . -iname '*.gltf' -o -iname '*.glb' -o -iname '*.stl') | sort > /tmp/real/list_mesh.txt
