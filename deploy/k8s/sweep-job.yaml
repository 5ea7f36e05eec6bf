# A sweep as a Kubernetes Indexed Job, one point per completion index (docs/cluster.md):
#   esail-bench sweep S.toml --set KEY=V1,V2 --out /data/sweep --plan-only   # N points, on the volume
#   set completions below to N, then: kubectl apply -f deploy/k8s/sweep-job.yaml
#   esail-bench sweep --collect /data/sweep
# `esail-bench sweep DIR --point` reads $JOB_COMPLETION_INDEX. The image must hold the
# esail-bench, esail-plant, esail-estimator and esail-controller binaries (ESAIL_BIN_DIR).
# Untested here: no cluster at hand; checked for YAML syntax and shape by deploy/slurm/test-array.sh.
apiVersion: batch/v1
kind: Job
metadata:
  name: esail-sweep
spec:
  completionMode: Indexed
  completions: 4            # the plan's number of points
  parallelism: 2            # lockstep points run side by side; use 1 for realtime points
  backoffLimit: 0           # a failing point is a result, not something to retry
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: point
          image: esail-bench:latest
          command: ["esail-bench", "sweep", "/data/sweep", "--point"]
          env:
            - name: ESAIL_BIN_DIR
              value: /usr/local/bin
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: data
              mountPath: /data
            # iceoryx2 keeps its shared memory in /dev/shm: give it room.
            - name: shm
              mountPath: /dev/shm
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: esail-sweep-data
        - name: shm
          emptyDir:
            medium: Memory
            sizeLimit: 512Mi
