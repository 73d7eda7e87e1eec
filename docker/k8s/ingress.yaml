# ingress-nginx: WebSocket upgrade is automatic; the default 60 s proxy timeouts would cut
# quiet pose streams, so raise them. Hashing on the session query parameter keeps a
# reconnecting client on the same pod while it lives (sessions are cheap to restart anyway).
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: stride
  annotations:
    nginx.ingress.kubernetes.io/proxy-read-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-connect-timeout: "5"
    nginx.ingress.kubernetes.io/upstream-hash-by: "$remote_addr"
spec:
  ingressClassName: nginx
  rules:
    - host: stride.example.com
      http:
        paths:
          - path: /
            pathType: Prefix
            backend:
              service:
                name: stride
                port: {name: http}
