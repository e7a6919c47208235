# The shared volume of a sharded build: the images, their list, the shards
# and the merged map. Every map pod and the merge pod mount it at /data, so
# it must be ReadWriteMany (NFS, CephFS, a cloud file store); give it your
# cluster's storageClassName. deploy/README.md says how to fill it.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: robohop-data
  labels:
    app.kubernetes.io/name: robohop
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 50Gi
  # storageClassName: nfs-client
