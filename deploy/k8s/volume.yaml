# The volume every shard pod and the merge pod share: the input mesh at
# /data/mesh.obj, the parts under /data/parts/, the merged output. It must
# be mountable by several pods at once (ReadWriteMany: NFS, CephFS, EFS...).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: radiant-data
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 50Gi
