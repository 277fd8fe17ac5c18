# The model library of every sssd pod (docs/models.md): one ReadWriteMany volume, so a model
# uploaded through one pod is found by all (an unknown id is looked up in the folder on
# demand). Needs a storage class that offers ReadWriteMany (NFS, CephFS, EFS, Azure Files...);
# set storageClassName to it. sssd keeps the folder within --models-quota (1 GiB by default).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: sss-models
  labels: {app.kubernetes.io/name: sssd, app.kubernetes.io/component: models}
spec:
  accessModes: [ReadWriteMany]
  # storageClassName: nfs-client
  resources:
    requests: {storage: 2Gi}
