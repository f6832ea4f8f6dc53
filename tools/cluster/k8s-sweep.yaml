# Run a uavsim sweep as a Kubernetes Indexed Job, then merge the shards.
#
#   tools/cluster/k8s-sweep.sh [tools/cluster/k8s-sweep.yaml]
#
# checks that SHARDS (ConfigMap) equals the shards Job's `completions`, deletes the Jobs of an
# earlier run (so that a rerun does not return their old results), applies this file, waits
# for every shard (until the Job is Complete or Failed: a failed Job ends the script at once,
# exit 1), then releases the merge Job (created suspended) and waits for it the same way.
#
# Pod K (K = $JOB_COMPLETION_INDEX, 0-based) runs
#   uavsim sweep $SWEEP --shard K/$SHARDS --out $OUT/parts/K --resume
# (--resume: a pod restarted after eviction or failure continues from its journal), and the
# merge pod runs `uavsim merge $OUT/parts/0 ... --out $OUT/merged`.
#
# Adapt before use: `image` (an image holding the uavsim binary and the sweep files),
# the ConfigMap (SWEEP, SHARDS, OUT), `completions` and `parallelism` (completions must equal
# SHARDS: k8s-sweep.sh refuses the manifest otherwise, naming both values), the CPU requests
# (RAYON_NUM_THREADS follows the CPU limit), and the ReadWriteMany PersistentVolumeClaim
# `uavsim-sweeps` that every pod mounts at /data.
#
# Retries: each shard index is retried up to 3 times on its own (backoffLimitPerIndex:
# Kubernetes 1.29 or newer, where it is on by default; GA in 1.33), so one failing shard
# neither uses up the others' retries nor stops them; exit code 2 (a bad sweep file, journal
# or shard: a retry cannot help) fails the index at once, and an eviction or pre-emption
# (DisruptionTarget) is not counted. The Job ends Failed once every index has ended and one
# has failed; k8s-sweep.sh then exits 1 and names the failed indexes.
apiVersion: v1
kind: ConfigMap
metadata:
  name: uavsim-sweep-config
data:
  SWEEP: /opt/uavsim/missions/sweeps/eve-radius.toml
  SHARDS: "4"
  OUT: /data/sweeps/eve-radius
---
apiVersion: batch/v1
kind: Job
metadata:
  name: uavsim-sweep-shards
spec:
  completionMode: Indexed
  completions: 4 # = SHARDS
  parallelism: 4
  backoffLimitPerIndex: 3
  podFailurePolicy:
    rules:
      - action: Ignore # evicted or pre-empted: not counted as a failure of the shard
        onPodConditions: [{ type: DisruptionTarget, status: "True" }]
      - action: FailIndex # a bad sweep file, journal or shard (exit 2): no retry can help
        onExitCodes: { containerName: shard, operator: In, values: [2] }
  template:
    spec:
      restartPolicy: Never # required by backoffLimitPerIndex and podFailurePolicy
      containers:
        - name: shard
          image: uavsim:latest
          envFrom:
            - configMapRef:
                name: uavsim-sweep-config
          env:
            - name: RAYON_NUM_THREADS
              valueFrom:
                resourceFieldRef:
                  resource: limits.cpu
          command: ["sh", "-c"]
          args:
            - >-
              exec uavsim sweep "$SWEEP" --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              --out "$OUT/parts/$JOB_COMPLETION_INDEX" --resume
          resources:
            requests: { cpu: "2", memory: 1Gi }
            limits: { cpu: "2", memory: 2Gi }
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: uavsim-sweeps
---
apiVersion: batch/v1
kind: Job
metadata:
  name: uavsim-sweep-merge
spec:
  suspend: true # released by k8s-sweep.sh once every shard has completed
  backoffLimit: 2
  podFailurePolicy:
    rules:
      - action: FailJob # merge refused the parts (exit 2): a retry cannot help
        onExitCodes: { containerName: merge, operator: In, values: [2] }
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: uavsim:latest
          envFrom:
            - configMapRef:
                name: uavsim-sweep-config
          command: ["sh", "-c"]
          args:
            - >-
              parts=""; k=0;
              while [ "$k" -lt "$SHARDS" ]; do parts="$parts $OUT/parts/$k"; k=$((k + 1)); done;
              exec uavsim merge $parts --out "$OUT/merged"
          resources:
            requests: { cpu: "1", memory: 1Gi }
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: uavsim-sweeps
