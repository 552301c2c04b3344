# The credentials the StatefulSet and the evaluators mount at
# /etc/hevsize/credentials (required: the manifests ship with tokens on): the
# tokens file (one `NAME ROLE SHA256HEX` line per token: the SHA-256 of each
# token, never the token), the coordinator's own token for the evaluators
# (evaluator.token, a submitter token listed in `tokens`) and, optionally,
# the server's certificate and key and the CA of client certificates (mutual
# TLS). Do not commit real values; make them and create the Secret from files:
#
#   bash deploy/make_credentials.sh secrets      # tokens, admin.token, evaluator.token
#   kubectl create secret generic hevsize-credentials \
#     --from-file=tokens=secrets/tokens --from-file=evaluator.token=secrets/evaluator.token
#     [--from-file=tls.crt=server.crt --from-file=tls.key=server.key --from-file=ca.crt=clients-ca.crt]
#
# and for TLS uncomment the matching flags in statefulset.yaml. Keys left out
# are simply absent files.
apiVersion: v1
kind: Secret
metadata:
  name: hevsize-credentials
  labels:
    app.kubernetes.io/name: hevsize
type: Opaque
stringData:
  tokens: |
    # NAME ROLE SHA256HEX   (ROLE: reader, submitter or admin)
    # ci submitter 0000000000000000000000000000000000000000000000000000000000000000
  evaluator.token: ""
  tls.crt: ""
  tls.key: ""
  ca.crt: ""
