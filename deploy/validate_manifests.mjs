// Validates deploy/kubernetes/*.yaml against the Kubernetes API schemas of the
// npm package kubernetes-models (JSON Schema, checked with ajv), and the
// hevsize-specific structure of the manifests and of deploy/docker-compose.yml:
//
//   npm install --no-save --no-package-lock --prefix /tmp/k8s-validate kubernetes-models@5.1.0 yaml@2.9.1
//   NODE_MODULES=/tmp/k8s-validate/node_modules node deploy/validate_manifests.mjs
//
// Exit 0 and "N passed, 0 failed" when every check passes; exit 1 naming each
// failure otherwise.
import { readFileSync, existsSync, readdirSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const modules = process.env.NODE_MODULES;
if (!modules) {
  console.error("validate_manifests: set NODE_MODULES to a node_modules holding kubernetes-models and yaml");
  process.exit(2);
}
const load = (p) => import(pathToFileURL(join(modules, p)).href);
const YAML = await load("yaml/dist/index.js");

let passed = 0;
let failed = 0;
function check(ok, what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    console.log(`FAIL: ${what}`);
  }
}

const k8sDir = join(here, "kubernetes");
const docs = [];
for (const f of readdirSync(k8sDir).filter((f) => f.endsWith(".yaml")).sort()) {
  for (const d of YAML.parseAllDocuments(readFileSync(join(k8sDir, f), "utf8"))) {
    check(d.errors.length === 0, `${f}: YAML parses (${d.errors.map((e) => e.message).join("; ")})`);
    const obj = d.toJS();
    if (obj) docs.push({ file: f, obj });
  }
}

// 1. Schema: every API object against its kubernetes-models class.
for (const { file, obj } of docs) {
  if (obj.kind === "Kustomization") {
    for (const r of obj.resources ?? []) check(existsSync(join(k8sDir, r)), `${file}: resource ${r} exists`);
    continue;
  }
  let Model;
  try {
    Model = (await load(`kubernetes-models/${obj.apiVersion}/${obj.kind}.js`))[obj.kind];
  } catch (e) {
    check(false, `${file}: ${obj.apiVersion} ${obj.kind} is a known Kubernetes kind`);
    continue;
  }
  try {
    new Model(obj).validate();
    check(true, "");
  } catch (e) {
    check(false, `${file}: ${obj.kind} ${obj.metadata?.name}: ${e.message}`);
  }
}

// 2. Structure that the schema cannot know.
const find = (kind, name) => docs.find((d) => d.obj.kind === kind && (!name || d.obj.metadata?.name === name))?.obj;
const sts = find("StatefulSet", "hevsize");
check(sts, "a StatefulSet hevsize");
if (sts) {
  const pod = sts.spec.template;
  const c = pod.spec.containers[0];
  check(sts.spec.replicas === 1, "StatefulSet: one replica (one SQLite writer)");
  check(find("Service", sts.spec.serviceName)?.spec?.clusterIP === "None", "StatefulSet: serviceName is a headless Service");
  const grpcPort = c.ports.find((p) => p.name === "grpc")?.containerPort;
  check(grpcPort === 50051, "container: port grpc 50051");
  check(c.ports.find((p) => p.name === "metrics")?.containerPort === 9464, "container: port metrics 9464");
  for (const probe of ["startupProbe", "readinessProbe", "livenessProbe"]) {
    check(c[probe]?.grpc?.port === grpcPort, `container: ${probe} is a native gRPC probe on ${grpcPort}`);
  }
  const args = c.args.join(" ");
  check(args.includes("--listen=0.0.0.0:50051"), "args: --listen on the gRPC port");
  check(args.includes("--db=/var/lib/hevsize/hevsize.db"), "args: --db on the data volume");
  check(args.includes("--metrics-listen=0.0.0.0:9464"), "args: --metrics-listen on the metrics port");
  const mounts = Object.fromEntries(c.volumeMounts.map((m) => [m.name, m]));
  check(sts.spec.volumeClaimTemplates?.[0]?.metadata?.name === "data" && mounts.data?.mountPath === "/var/lib/hevsize",
        "the volume claim data is mounted at /var/lib/hevsize");
  const cred = pod.spec.volumes.find((v) => v.name === "credentials");
  check(cred?.secret?.secretName === "hevsize-credentials" && cred.secret.optional === false && mounts.credentials?.readOnly,
        "the Secret hevsize-credentials is mounted read-only and required (tokens on)");
  check(args.includes("--tokens=/etc/hevsize/credentials/tokens"), "args: --tokens from the Secret (tokens on)");
  check(args.includes("--evaluator-token-file=/etc/hevsize/credentials/evaluator.token"),
        "args: --evaluator-token-file from the Secret (the evaluators require tokens)");
  check(args.includes("--http-listen=0.0.0.0:8080") && c.ports.find((p) => p.name === "http")?.containerPort === 8080,
        "args: --http-listen on the container's http port 8080 (the dashboard)");
  const cycles = pod.spec.volumes.find((v) => v.name === "cycles");
  check(args.includes("--cycles-dir=/etc/hevsize/cycles") && mounts.cycles?.mountPath === "/etc/hevsize/cycles" &&
        cycles?.configMap?.name === "hevsize-cycles" && cycles.configMap.optional === true,
        "args: --cycles-dir on the optional ConfigMap hevsize-cycles");
  check(find("Service", "hevsize")?.spec?.ports?.some((p) => p.port === 8080 && p.targetPort === "http"),
        "Service hevsize: port 8080 to the dashboard");
  check(pod.spec.securityContext?.runAsNonRoot === true && c.securityContext?.readOnlyRootFilesystem === true &&
        c.securityContext?.allowPrivilegeEscalation === false, "non-root, read-only root, no privilege escalation");
  check(args.includes("--evaluators=dns:///hevsize-evaluators.$(POD_NAMESPACE).svc.cluster.local:50052") &&
        c.env?.some((e) => e.name === "POD_NAMESPACE" && e.valueFrom?.fieldRef?.fieldPath === "metadata.namespace"),
        "args: --evaluators resolves the evaluators' headless Service in the pod's namespace");
}
// Every Service selects the pods of exactly one workload, and its target
// ports exist there.
const workloads = docs.filter((d) => ["StatefulSet", "Deployment"].includes(d.obj.kind)).map((d) => d.obj);
for (const svc of docs.filter((d) => d.obj.kind === "Service").map((d) => d.obj)) {
  const sel = svc.spec.selector ?? {};
  const selected = workloads.filter((w) =>
    Object.entries(sel).every(([k, v]) => w.spec.template.metadata.labels[k] === v));
  check(selected.length === 1, `Service ${svc.metadata.name} selects the pods of one workload (${selected.length})`);
  const containers = selected[0]?.spec.template.spec.containers ?? [];
  for (const p of svc.spec.ports) {
    check(containers.some((c) => c.ports.some((cp) => cp.name === p.targetPort)),
          `Service ${svc.metadata.name}: targetPort ${p.targetPort} exists`);
  }
}
// The evaluators (docs/design/scale-out.md): a Deployment behind a headless
// Service, scaled by a HorizontalPodAutoscaler.
const ev = find("Deployment", "hevsize-evaluator");
check(ev, "a Deployment hevsize-evaluator");
if (ev) {
  const pod = ev.spec.template;
  const c = pod.spec.containers[0];
  const args = c.args.join(" ");
  check(args.includes("--role=evaluator") && !args.includes("--db"), "evaluator args: --role=evaluator, no --db");
  check(args.includes("--listen=0.0.0.0:50052") && c.ports.find((p) => p.name === "grpc")?.containerPort === 50052,
        "evaluator: listens on its grpc port 50052");
  check(/--max-connection-age-s=\d+/.test(args), "evaluator args: --max-connection-age-s (coordinators re-resolve)");
  const workers = Number(/--workers=(\d+)/.exec(args)?.[1]);
  check(workers > 0 && String(workers) === String(c.resources?.requests?.cpu),
        "evaluator: --workers equals its CPU request (the HPA's utilization base)");
  check(c.readinessProbe?.grpc?.port === 50052 && c.readinessProbe.grpc.service === "hevsize.v1.EvaluatorService",
        "evaluator: readiness is the gRPC health of hevsize.v1.EvaluatorService");
  check(args.includes("--tokens=/etc/hevsize/credentials/tokens") &&
        pod.spec.volumes?.find((v) => v.name === "credentials")?.secret?.optional === false,
        "evaluator: --tokens from the required Secret (it listens beyond loopback)");
  check(!pod.spec.volumes?.some((v) => v.persistentVolumeClaim) && !ev.spec.volumeClaimTemplates,
        "evaluator: stateless (no persistent volume)");
  check(pod.spec.securityContext?.runAsNonRoot === true && c.securityContext?.readOnlyRootFilesystem === true &&
        c.securityContext?.allowPrivilegeEscalation === false, "evaluator: non-root, read-only root, no privilege escalation");
  const evs = find("Service", "hevsize-evaluators");
  check(evs?.spec?.clusterIP === "None" && evs.spec.selector?.["app.kubernetes.io/name"] === pod.metadata.labels["app.kubernetes.io/name"],
        "Service hevsize-evaluators: headless, selects the evaluator pods");
  check(evs?.spec?.ports?.some((p) => p.port === 50052 && p.targetPort === "grpc"), "Service hevsize-evaluators: port 50052");
  const hpa = find("HorizontalPodAutoscaler", "hevsize-evaluator");
  check(hpa?.spec?.scaleTargetRef?.kind === "Deployment" && hpa.spec.scaleTargetRef.name === "hevsize-evaluator",
        "HorizontalPodAutoscaler hevsize-evaluator scales the evaluator Deployment");
  check(hpa && hpa.spec.minReplicas >= 1 && hpa.spec.maxReplicas >= hpa.spec.minReplicas &&
        hpa.spec.metrics?.some((m) => m.resource?.name === "cpu"), "HorizontalPodAutoscaler: replica range and a CPU target");
}
const secret = find("Secret", "hevsize-credentials");
check(secret && ["tokens", "evaluator.token", "tls.crt", "tls.key", "ca.crt"].every((k) => k in (secret.stringData ?? {})),
      "secret.example.yaml: keys tokens, evaluator.token, tls.crt, tls.key, ca.crt");

// 3. docker-compose.yml.
const composeFile = join(here, "docker-compose.yml");
const compose = YAML.parse(readFileSync(composeFile, "utf8"));
const svc = compose?.services?.hevsize;
check(svc, "docker-compose.yml: a service hevsize");
if (svc) {
  check(svc.build?.dockerfile === "deploy/Dockerfile" && existsSync(resolve(here, svc.build.context, svc.build.dockerfile)),
        "docker-compose.yml: builds deploy/Dockerfile from the repository root");
  check(svc.healthcheck?.test?.join(" ").includes("--probe 127.0.0.1:50051"), "docker-compose.yml: health check via --probe");
  check(svc.ports.every((p) => String(p).startsWith("127.0.0.1:")), "docker-compose.yml: ports published on loopback only");
  check(svc.volumes.some((v) => v.endsWith(":/var/lib/hevsize")) && "hevsize-data" in (compose.volumes ?? {}),
        "docker-compose.yml: a named volume for /var/lib/hevsize");
  const cmd = svc.command ?? [];
  check(cmd.includes("--tokens=/run/secrets/tokens") && cmd.includes("--evaluator-token-file=/run/secrets/evaluator.token") &&
        ["tokens", "evaluator.token"].every((k) => (svc.secrets ?? []).includes(k) && compose.secrets?.[k]?.file),
        "docker-compose.yml: tokens on (--tokens, --evaluator-token-file from file secrets)");
  check(cmd.includes("--http-listen=0.0.0.0:8080") && svc.ports.includes("127.0.0.1:8080:8080"),
        "docker-compose.yml: the dashboard on 8080, published on loopback");
  check(cmd.includes("--cycles-dir=/etc/hevsize/cycles") && svc.volumes.some((v) => v.endsWith(":/etc/hevsize/cycles:ro")),
        "docker-compose.yml: --cycles-dir on a read-only mount");
}

// The compose file's evaluators: two, and the coordinator sends to both.
const evaluators = Object.entries(compose?.services ?? {}).filter(([, v]) =>
  (v.command ?? []).includes("--role=evaluator"));
check(evaluators.length === 2, "docker-compose.yml: two evaluator services");
if (svc && evaluators.length === 2) {
  const target = (svc.command ?? []).find((a) => a.startsWith("--evaluators="));
  const alias = /^--evaluators=dns:\/\/\/([^:]+):50052$/.exec(target ?? "")?.[1];
  check(alias && evaluators.every(([, e]) => e.networks?.default?.aliases?.includes(alias)),
        "docker-compose.yml: --evaluators resolves a network alias that both evaluators carry");
  for (const [name, e] of evaluators) {
    check(!(e.command ?? []).some((a) => a.startsWith("--db")) && !e.volumes,
          `docker-compose.yml: ${name} has no database and no volume`);
    check(e.healthcheck?.test?.join(" ").includes("--probe 127.0.0.1:50052"), `docker-compose.yml: ${name} health check`);
    check(!e.ports, `docker-compose.yml: ${name} publishes no port (internal)`);
    check((e.command ?? []).includes("--tokens=/run/secrets/tokens") && (e.secrets ?? []).includes("tokens"),
          `docker-compose.yml: ${name} requires tokens`);
  }
}

console.log(`validate_manifests: ${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
