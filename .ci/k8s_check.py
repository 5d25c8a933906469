#!/usr/bin/env python3
"""Checks the Kubernetes manifests of deploy/k8s/: each against the
Kubernetes API's JSON schema (kubernetes-validate, strict: no unknown
fields), then what makes the sharded run work: the shard Job is Indexed,
its completions equal the N of --shard, each pod's shard index and part
name come from JOB_COMPLETION_INDEX, and the merge Job joins N parts of
the same names from the same volume."""
import re
import sys
from pathlib import Path

import kubernetes_validate
import yaml

root = Path(__file__).resolve().parent.parent / "deploy" / "k8s"
docs = {}
for path in sorted(root.glob("*.yaml")):
    for doc in yaml.safe_load_all(path.read_text()):
        kubernetes_validate.validate(doc, kubernetes_validate.latest_version(), strict=True)
        docs[doc["metadata"]["name"]] = doc
        print(f"{path.name}: {doc['kind']} {doc['metadata']['name']} valid (strict schema)")

shards, merge, volume = docs["radiant-shards"], docs["radiant-merge"], docs["radiant-data"]
spec = shards["spec"]
assert spec["completionMode"] == "Indexed", "the shard Job must be an Indexed Job"
n = spec["completions"]
assert 1 <= spec["parallelism"] <= n
pod = spec["template"]["spec"]
assert pod["restartPolicy"] == "Never"
command = " ".join(pod["containers"][0]["args"])
m = re.search(r'--shard "\$\{JOB_COMPLETION_INDEX\}/(\d+)"', command)
assert m, f"--shard must take its index from JOB_COMPLETION_INDEX: {command}"
assert int(m.group(1)) == n, f"--shard .../{m.group(1)} but completions: {n}"
assert "--shard-resume" in command, "a retried pod should skip a verified part"
part = re.search(r'-o "(/\S+)-\$\{JOB_COMPLETION_INDEX\}\.rsh"', command)
assert part, f"the part path must carry the index: {command}"

env = {e["name"]: e["value"] for e in merge["spec"]["template"]["spec"]["containers"][0]["env"]}
assert int(env["RADIANT_SHARDS"]) == n, "the merge Job must join as many parts as there are shards"
merge_command = " ".join(merge["spec"]["template"]["spec"]["containers"][0]["args"])
assert "radiant merge" in merge_command and f"{part.group(1)}-%g.rsh" in merge_command, merge_command
# In a container's args, Kubernetes replaces $(NAME) by a variable; the
# shell's $( must be written $$(.
assert not re.search(r"(?<!\$)\$\((?!\()", merge_command.replace("$$", "")), merge_command
claims = {
    v["persistentVolumeClaim"]["claimName"]
    for d in (shards, merge)
    for v in d["spec"]["template"]["spec"]["volumes"]
}
assert claims == {volume["metadata"]["name"]}, claims
assert "ReadWriteMany" in volume["spec"]["accessModes"], "shard pods on several nodes share the volume"
print(f"k8s: Indexed Job of {n} shards and its merge Job check out")
sys.exit(0)
