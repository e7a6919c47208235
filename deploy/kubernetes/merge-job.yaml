# The merge step of a sharded build: joins the N shards of map-job.yaml into
# the map one `robohop map` run gives. Apply it after the map Job completed
# (kubectl wait --for=condition=complete job/robohop-map); robohop merge
# refuses a missing or foreign shard, naming it, and then writes nothing.
apiVersion: batch/v1
kind: Job
metadata:
  name: robohop-merge
  labels:
    app.kubernetes.io/name: robohop
    app.kubernetes.io/component: merge
spec:
  completions: 1
  backoffLimit: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: robohop
        app.kubernetes.io/component: merge
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: robohop:latest
          command:
            - robohop
            - merge
            - --shards
            - /data/shards
            - -o
            - /data/map.db
            - --json
          resources:
            requests:
              cpu: "1"
              memory: 4Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: robohop-data
