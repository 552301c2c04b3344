# One replica (the database is one SQLite file with one writer) with a
# persistent volume for it. Native gRPC probes (grpc.health.v1, plaintext):
# the server reports SERVING once its study manager has started.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: hevsize
spec:
  replicas: 1
  serviceName: hevsize-headless
  selector:
    matchLabels:
      app.kubernetes.io/name: hevsize
  updateStrategy:
    type: RollingUpdate
  template:
    metadata:
      labels:
        app.kubernetes.io/name: hevsize
    spec:
      # SIGTERM: running batches finish, unfinished studies are replayed at
      # the next start.
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: hevsize
          image: hevsize:0.1.0
          imagePullPolicy: IfNotPresent
          args:
            - --listen=0.0.0.0:50051
            - --db=/var/lib/hevsize/hevsize.db
            - --metrics-listen=0.0.0.0:9464
            - --http-listen=0.0.0.0:8080  # the dashboard (port http of service.yaml)
            - --cycles-dir=/etc/hevsize/cycles  # the ConfigMap hevsize-cycles, when it exists
            - --log-format=json
            # Tokens are on: the Secret hevsize-credentials must exist
            # (secret.example.yaml; deploy/make_credentials.sh makes the files).
            - --tokens=/etc/hevsize/credentials/tokens
            # Scale-out (docs/design/scale-out.md): cache misses go to the evaluator
            # replicas of evaluator.yaml (round_robin over the headless
            # Service's pods, health-checked; local fallback when none answers).
            # Remove these two lines to evaluate on this pod only.
            - --evaluators=dns:///hevsize-evaluators.$(POD_NAMESPACE).svc.cluster.local:50052
            - --evaluator-concurrency=32  # the evaluators' --workers in total at maxReplicas
            - --evaluator-token-file=/etc/hevsize/credentials/evaluator.token
            # TLS (optional): add the files to the Secret (secret.example.yaml)
            # and uncomment the flags.
            # - --tls-cert=/etc/hevsize/credentials/tls.crt
            # - --tls-key=/etc/hevsize/credentials/tls.key
            # - --tls-client-ca=/etc/hevsize/credentials/ca.crt
          env:
            - name: POD_NAMESPACE  # for --evaluators
              valueFrom:
                fieldRef:
                  fieldPath: metadata.namespace
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
            - name: http
              containerPort: 8080
              protocol: TCP
          # Kubernetes' gRPC probes speak plaintext: with TLS on the gRPC
          # port, replace the three `grpc:` actions by `tcpSocket: {port: grpc}`.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/hevsize
            - name: credentials
              mountPath: /etc/hevsize/credentials
              readOnly: true
            - name: cycles
              mountPath: /etc/hevsize/cycles
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: credentials
          secret:
            secretName: hevsize-credentials
            optional: false  # tokens are on: the pod waits for the Secret
            defaultMode: 0440  # owner root, group fsGroup 10001: readable by the server only
        # Route CSVs served under their file names (--cycles-dir):
        #   kubectl create configmap hevsize-cycles --from-file=route-a.csv --from-file=route-b.csv
        # (a ConfigMap holds at most 1 MiB). Absent: only the built-in and uploaded cycles.
        - name: cycles
          configMap:
            name: hevsize-cycles
            optional: true
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 64Mi
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 5Gi
