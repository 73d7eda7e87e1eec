apiVersion: apps/v1
kind: Deployment
metadata:
  name: stride
  labels: {app: stride}
spec:
  replicas: 3
  selector:
    matchLabels: {app: stride}
  template:
    metadata:
      labels: {app: stride}
    spec:
      # SIGTERM makes the daemon send every client a close frame and exit within a second;
      # the preStop sleep first lets endpoint removal reach the ingress so no new sessions land.
      terminationGracePeriodSeconds: 20
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      containers:
        - name: stride
          image: stride:latest
          imagePullPolicy: IfNotPresent
          args: ["--host", "0.0.0.0", "--port", "8080",
                 "--model", "/opt/stride/models/default.gpdm", "--web", "/opt/stride/web"]
          ports:
            - {name: http, containerPort: 8080}
          env:
            - {name: OPENBLAS_NUM_THREADS, value: "1"}
          resources:
            # The simulation uses both cores of a pod when it has them; one core per pod
            # scales out cleanly behind the Service.
            requests: {cpu: "1", memory: "256Mi"}
            limits: {cpu: "2", memory: "1Gi"}
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          lifecycle:
            preStop:
              exec:
                command: ["/bin/sh", "-c", "sleep 5"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: ["ALL"]}
