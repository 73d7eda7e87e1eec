# ingress-nginx: WebSocket upgrade is automatic; the default 60 s proxy timeouts would cut
# quiet pose streams, so raise them. No affinity: a reconnect starts a new session anyway
# (the daemon has no session resume), so plain balancing spreads best. Connections per client
# address are capped here, since the pods see only the ingress' address.
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: stride
  annotations:
    nginx.ingress.kubernetes.io/proxy-read-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-connect-timeout: "5"
    nginx.ingress.kubernetes.io/limit-connections: "64"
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
