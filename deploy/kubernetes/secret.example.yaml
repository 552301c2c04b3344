# The credentials the StatefulSet mounts (optional) at /etc/hevsize/credentials:
# the server's certificate and key, the CA of client certificates (mutual
# TLS) and the tokens file (one `NAME ROLE SHA256HEX` line per token: the
# SHA-256 of each token, never the token). Do not commit real values; create
# it from files instead:
#
#   kubectl create secret generic hevsize-credentials \
#     --from-file=tls.crt=server.crt --from-file=tls.key=server.key \
#     --from-file=ca.crt=clients-ca.crt --from-file=tokens=tokens
#
# then uncomment the matching flags in statefulset.yaml. Keys left out are
# simply absent files.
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
  tls.crt: ""
  tls.key: ""
  ca.crt: ""
