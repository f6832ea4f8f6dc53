# Run a uavsim sweep as a Kubernetes Indexed Job, then merge the shards.
#
#   tools/cluster/k8s-sweep.sh [tools/cluster/k8s-sweep.yaml]
#
# applies this file, waits for every shard, then releases the merge Job (created suspended)
# and waits for it. By hand:
#   kubectl apply -f tools/cluster/k8s-sweep.yaml
#   kubectl wait --for=condition=complete --timeout=48h job/uavsim-sweep-shards
#   kubectl patch job uavsim-sweep-merge --type=merge -p '{"spec":{"suspend":false}}'
#   kubectl wait --for=condition=complete --timeout=1h job/uavsim-sweep-merge
#
# Pod K (K = $JOB_COMPLETION_INDEX, 0-based) runs
#   uavsim sweep $SWEEP --shard K/$SHARDS --out $OUT/parts/K --resume
# (--resume: a pod restarted after eviction or failure continues from its journal), and the
# merge pod runs `uavsim merge $OUT/parts/0 ... --out $OUT/merged`.
#
# Adapt before use: `image` (an image holding the uavsim binary and the sweep files),
# the ConfigMap (SWEEP, SHARDS, OUT), `completions` and `parallelism` (completions must equal
# SHARDS), the CPU requests (RAYON_NUM_THREADS follows the CPU limit), and the
# ReadWriteMany PersistentVolumeClaim `uavsim-sweeps` that every pod mounts at /data.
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
  backoffLimit: 8
  template:
    spec:
      restartPolicy: OnFailure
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
