# Experiment 2 (all 16 TAR x ORPP pairs x 100 worlds) as a Kubernetes Indexed Job of 8 shards.
#
#   kubectl apply -f scripts/cluster/montecarlo-indexed-job.yaml
#   # when the job has completed, copy /results/shard-* out of the volume, then:
#   armsp merge shard-* --out mc
#
# Kubernetes sets JOB_COMPLETION_INDEX (0 to completions − 1) in each pod; `--shards` must equal
# `completions`. The image must hold the `armsp` binary (`cargo build --release -p armsp`) and
# the repository's configs/ directory at /armsp; the claim `armsp-results` must exist (or
# replace the volume with one of your cluster's).
apiVersion: batch/v1
kind: Job
metadata:
  name: armsp-montecarlo
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: armsp
          image: armsp:latest
          workingDir: /armsp
          command: ["/bin/sh", "-c"]
          args:
            - >-
              armsp montecarlo --runs 100 --config configs/chapter5-montecarlo.toml
              --shards 8 --threads 2 --out /results/shard-${JOB_COMPLETION_INDEX}
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: armsp-results}
