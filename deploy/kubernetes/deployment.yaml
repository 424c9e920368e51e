# satrack: a stateless HTTP/JSON service. Scale it by adding replicas behind the
# Service (the HorizontalPodAutoscaler in hpa.yaml does this on CPU).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: satrack
  labels:
    app.kubernetes.io/name: satrack
    app.kubernetes.io/component: api
    app.kubernetes.io/version: "0.1.0"
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: satrack
      app.kubernetes.io/component: api
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: satrack
        app.kubernetes.io/component: api
        app.kubernetes.io/version: "0.1.0"
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8081"
        prometheus.io/path: /metrics
    spec:
      # 5 s preStop pause + 30 s drain (SATRACK_DRAIN_TIMEOUT_S, which covers the
      # 30 s request timeout) + 5 s to close and exit = 40 s before SIGKILL.
      terminationGracePeriodSeconds: 40
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: satrack
              app.kubernetes.io/component: api
      containers:
        - name: satrack
          image: satrack:0.1.0
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
            # /healthz and /metrics only, outside the public port's connection
            # limit and timeouts: a flood of half-sent requests on 8080 cannot
            # fail the probes and have a healthy pod restarted.
            - name: admin
              containerPort: 8081
              protocol: TCP
          env:
            - name: SATRACK_BIND
              value: "0.0.0.0:8080"
            - name: SATRACK_ADMIN_BIND
              value: "0.0.0.0:8081"
            - name: SATRACK_LOG_FORMAT
              value: json
            # Compute requests in flight per pod; more are answered at once with
            # 503 and Retry-After: 2 (load shedding, not queueing).
            - name: SATRACK_CONCURRENCY_LIMIT
              value: "64"
            - name: SATRACK_REQUEST_TIMEOUT_S
              value: "30"
            # The memory budgets that resources.limits.memory below is sized for.
            - name: SATRACK_MEMORY_BUDGET_MIB
              value: "256"
            - name: SATRACK_BODY_MEMORY_MIB
              value: "64"
            - name: SATRACK_MAX_CONNECTIONS
              value: "1024"
            # After SIGTERM, in-flight requests get this long, then every
            # connection is closed: at most the grace period (40) minus the
            # preStop pause (5) minus a 5 s margin.
            - name: SATRACK_DRAIN_TIMEOUT_S
              value: "30"
          resources:
            # The memory limit covers the budgets: 30 MiB at rest + 256 MiB of
            # requests' working memory (SATRACK_MEMORY_BUDGET_MIB) + 64 MiB of
            # requests' bodies (SATRACK_BODY_MEMORY_MIB) + 129 MiB of connection
            # buffers (1,032 connections x 128 KiB) = 479 MiB; see docs/operations.md.
            requests:
              cpu: 250m
              memory: 64Mi
            limits:
              cpu: "2"
              memory: 512Mi
          # /healthz is outside the concurrency limit, so a pod busy shedding
          # compute requests still answers its probes; on the admin port, it is
          # outside the public connection limit too.
          readinessProbe:
            httpGet:
              path: /healthz
              port: admin
            initialDelaySeconds: 1
            periodSeconds: 5
            timeoutSeconds: 2
            successThreshold: 1
            failureThreshold: 2
          livenessProbe:
            httpGet:
              path: /healthz
              port: admin
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          lifecycle:
            # The image has no shell but is Debian slim, so /bin/sleep exists.
            # The pause lets the endpoints controller and kube-proxy take the pod
            # out of the Service before SIGTERM stops it accepting connections.
            preStop:
              exec:
                command: ["/bin/sleep", "5"]
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            runAsGroup: 10001
            readOnlyRootFilesystem: true
            allowPrivilegeEscalation: false
            privileged: false
            capabilities:
              drop: ["ALL"]
            seccompProfile:
              type: RuntimeDefault
