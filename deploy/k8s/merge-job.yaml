# Joins the N parts of radiant-shards into what one machine would have
# written. Apply it once the Indexed Job is complete:
#
#   kubectl wait --for=condition=complete --timeout=24h job/radiant-shards
#   kubectl apply -f deploy/k8s/merge-job.yaml
#   kubectl logs job/radiant-merge
#
# ($$ is Kubernetes' escape for a $ the shell is to see.)
# merge refuses (exit code 2, naming the file) a missing, duplicate or
# damaged part, or parts of other inputs, so a premature run fails
# instead of writing a wrong matrix.
apiVersion: batch/v1
kind: Job
metadata:
  name: radiant-merge
  labels:
    app: radiant
spec:
  completions: 1
  backoffLimit: 0
  template:
    metadata:
      labels:
        app: radiant
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: radiant:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              radiant merge $$(seq -f '/data/parts/part-%g.rsh' 0 $$((RADIANT_SHARDS - 1)))
              -o /data/F.npz
          env:
            - name: RADIANT_SHARDS
              value: "8"
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: radiant-data
