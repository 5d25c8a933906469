# A sharded radiant run as a Kubernetes Indexed Job: pod k (its
# JOB_COMPLETION_INDEX, from 0) computes shard k/N and writes its part to
# the shared volume. N is both `completions` and the N of --shard: change
# them together (and `parallelism`, the pods running at once).
#
#   kubectl apply -f deploy/k8s/volume.yaml
#   kubectl apply -f deploy/k8s/shards-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/radiant-shards
#   kubectl apply -f deploy/k8s/merge-job.yaml
#
# A pod that fails is retried (backoffLimitPerIndex); the retry skips the
# work when its part is already there and verifies (--shard-resume).
apiVersion: batch/v1
kind: Job
metadata:
  name: radiant-shards
  labels:
    app: radiant
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    metadata:
      labels:
        app: radiant
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: radiant:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              mkdir -p /data/parts &&
              radiant viewfactors /data/mesh.obj --surfaces faces --threshold 1e-6
              --shard "${JOB_COMPLETION_INDEX}/8" --shard-resume --quiet
              -o "/data/parts/part-${JOB_COMPLETION_INDEX}.rsh"
          env:
            - name: RADIANT_SHARDS
              value: "8"
          resources:
            requests:
              cpu: "4"
              memory: 4Gi
            limits:
              memory: 8Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: radiant-data
