# Stateless DP evaluator replicas (hevsize-server --role evaluator;
# docs/design/scale-out.md): the coordinator (the StatefulSet hevsize) sends its cache
# misses to them over one gRPC channel with round_robin load balancing and
# client-side health checks, resolving the headless Service below
# (--evaluators=dns:///hevsize-evaluators.<namespace>.svc.cluster.local:50052:
# one address per ready pod). The evaluators close each connection after
# --max-connection-age-s, so the coordinator re-resolves and a new replica
# gets work within that time. No database, no volume: any replica can be
# added or removed at any time; a removed one's running designs are retried
# on the others (or computed by the coordinator).
apiVersion: v1
kind: Service
metadata:
  name: hevsize-evaluators
spec:
  clusterIP: None  # headless: DNS answers every ready pod's address
  publishNotReadyAddresses: false
  selector:
    app.kubernetes.io/name: hevsize-evaluator
  ports:
    - name: grpc
      port: 50052
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
      appProtocol: http
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: hevsize-evaluator
spec:
  replicas: 2  # the HorizontalPodAutoscaler below owns the count
  selector:
    matchLabels:
      app.kubernetes.io/name: hevsize-evaluator
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: hevsize-evaluator
        app.kubernetes.io/component: evaluator
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      # SIGTERM: NOT_SERVING at once (coordinators stop picking the pod),
      # running designs get 2 s, the rest are retried elsewhere.
      terminationGracePeriodSeconds: 10
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: evaluator
          image: hevsize:0.1.0
          imagePullPolicy: IfNotPresent
          args:
            - --role=evaluator
            - --listen=0.0.0.0:50052
            # One design per core of the CPU request (the container sees the
            # node's cores, not its quota): keep --workers equal to it.
            - --workers=2
            - --max-connection-age-s=60
            - --metrics-listen=0.0.0.0:9464
            - --log-format=json
            # Tokens are on (the Secret hevsize-credentials, as in
            # statefulset.yaml): the coordinator calls with its submitter
            # token (--evaluator-token-file evaluator.token).
            - --tokens=/etc/hevsize/credentials/tokens
            # TLS (optional): the coordinator then needs --evaluator-tls-ca.
            # - --tls-cert=/etc/hevsize/credentials/tls.crt
            # - --tls-key=/etc/hevsize/credentials/tls.key
          ports:
            - name: grpc
              containerPort: 50052
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          # Native gRPC probes on the evaluator's health service name (the
          # one the coordinators watch).
          readinessProbe:
            grpc:
              port: 50052
              service: hevsize.v1.EvaluatorService
            periodSeconds: 5
            timeoutSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50052
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: credentials
              mountPath: /etc/hevsize/credentials
              readOnly: true
      volumes:
        - name: credentials
          secret:
            secretName: hevsize-credentials
            optional: false  # tokens are on: the pod waits for the Secret
            defaultMode: 0440
---
# More replicas while studies keep them busy: CPU utilization of the
# request (the DP is CPU-bound; an idle replica uses none). Scaling down
# waits 5 minutes, so that a study's next batch finds the replicas.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: hevsize-evaluator
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: hevsize-evaluator
  minReplicas: 2
  maxReplicas: 16
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
