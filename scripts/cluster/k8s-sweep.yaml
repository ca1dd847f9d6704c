# A GazeRace sweep as a Kubernetes Indexed Job: pod i (JOB_COMPLETION_INDEX = 0..N-1) flies
# shard i+1 of N and writes its part to a shared volume; merge afterwards with
#   gazerace bench merge sweep.json /out/part-*-of-8.json
# `completions` is N; keep the two 8s below in step with it. The image must hold the
# gazerace binary on PATH and the repository's tracks/ and sweeps/ under /gazerace (any
# Debian-based image with the release binary copied in will do: the bots need no GPU); tag it
# (gazerace:0.1 here) so a locally built image is not pulled. The parts go to a volume every
# pod can write at once (ReadWriteMany), claimed below.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: gazerace-sweep-out
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: gazerace-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: gazerace:0.1
          imagePullPolicy: IfNotPresent
          workingDir: /gazerace
          command: ["/bin/sh", "-c"]
          args:
            - >-
              K=$((JOB_COMPLETION_INDEX + 1));
              exec gazerace bench --sweep sweeps/targets.ron --shard "$K/8"
              --threads 2 --json "/out/part-$K-of-8.json"
          resources:
            requests: {cpu: "2", memory: 1Gi}
          volumeMounts:
            - {name: out, mountPath: /out}
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: gazerace-sweep-out
