# A plantbench sweep as a Kubernetes Indexed Job: pod K of `completions` runs shard K/N of the
# cases into a shared volume; a pod that is rescheduled resumes where it stopped. Build an
# image holding the plantbench binary and the repository (scenarios/, robots/), then:
#   kubectl apply -f scenarios/cluster/sweep-indexed-job.yaml
# and, when the Job completes, merge the tables:
#   plantbench sweep scenarios/tendon3_aprbs.toml --out /shared/sweeps --merge-only
apiVersion: batch/v1
kind: Job
metadata:
  name: plantbench-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: plantbench:latest
          workingDir: /plantbench
          env:
            - name: SCENARIO
              value: scenarios/tendon3_aprbs.toml
            - name: OUT
              value: /shared/sweeps
            - name: SHARDS
              value: "8"   # keep equal to completions
          command: ["/bin/sh", "-c"]
          args:
            - >-
              plantbench sweep "$SCENARIO" --out "$OUT" --shard "$JOB_COMPLETION_INDEX/$SHARDS" --jobs 1 --resume
          resources:
            requests:
              cpu: "1"
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: plantbench-sweeps
