# The governing (headless) Service of the StatefulSet, and the Service that
# clients (gRPC 50051), Prometheus (9464) and browsers (the dashboard, 8080) reach.
apiVersion: v1
kind: Service
metadata:
  name: hevsize-headless
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: hevsize
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: grpc
---
apiVersion: v1
kind: Service
metadata:
  name: hevsize
  annotations:
    prometheus.io/scrape: "true"
    prometheus.io/port: "9464"
    prometheus.io/path: /metrics
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: hevsize
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
      appProtocol: http
    - name: http  # the dashboard and its JSON API (--http-listen)
      port: 8080
      targetPort: http
      protocol: TCP
      appProtocol: http
