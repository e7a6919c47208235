# A sharded robohop map build as a Kubernetes Indexed Job: pod K of N runs
#   robohop map --image-list /data/images.txt -o /data/shards --shard auto/N
# with K from JOB_COMPLETION_INDEX (set by Kubernetes in Indexed mode).
# Shards are contiguous ranges of the list, written atomically and
# idempotent: a retried pod redoes its shard from the start, a finished one
# is not redone. N is written twice: `completions` and `auto/N` must agree
# (deploy/kubernetes/check_manifests.py, CTest kubernetes_manifests, checks).
# When every index succeeded, apply merge-job.yaml (deploy/README.md).
apiVersion: batch/v1
kind: Job
metadata:
  name: robohop-map
  labels:
    app.kubernetes.io/name: robohop
    app.kubernetes.io/component: map
spec:
  completionMode: Indexed
  completions: 4        # N shards (also in --shard auto/4 below)
  parallelism: 4        # pods at once
  backoffLimit: 4       # retries over all indexes (Kubernetes >= 1.29: backoffLimitPerIndex)
  template:
    metadata:
      labels:
        app.kubernetes.io/name: robohop
        app.kubernetes.io/component: map
    spec:
      restartPolicy: Never
      containers:
        - name: map
          image: robohop:latest   # an image with robohop installed (cmake --install)
          command:
            - robohop
            - map
            - --image-list
            - /data/images.txt
            - -o
            - /data/shards
            - --shard
            - auto/4
            - --threads
            - "1"
            # the map options of the build, the same for every pod, e.g.
            # - --keypoints
            # - sift
            # neural models on a GPU (and nvidia.com/gpu below):
            # - --segmenter
            # - sam
            # - --segmenter-model-dir
            # - /data/models/sam
            # - --device
            # - cuda
          resources:
            requests:
              cpu: "1"
              memory: 2Gi
            limits:
              memory: 4Gi
              # nvidia.com/gpu: 1
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: robohop-data
