# The hevsize documentation site. Build it with Debian 12's mkdocs (1.4):
#   mkdocs build --strict            # into site/
#   mkdocs serve                     # http://127.0.0.1:8000/
# tests/docs/check_docs.sh builds it with --strict (every internal link must
# resolve) and checks that every docs/*.md page a source comment names exists.
# Only the built-in themes and the built-in search plugin: nothing beyond
# Debian's mkdocs package.
site_name: hevsize
site_description: Sizing and energy management of a heavy parallel hybrid-electric truck (bilevel DP + SQP), as a gRPC service
docs_dir: docs
strict: true
use_directory_urls: false
theme:
  name: readthedocs
  navigation_depth: 3
  collapse_navigation: false
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
  - admonition
  - attr_list
nav:
  - Home: index.md
  - Tutorial:
      - Size a truck for your own route: tutorial/your-own-route.md
      - From Python: tutorial/from-python.md
      - From MATLAB/Octave: tutorial/from-matlab.md
  - How-to guides:
      - Cost-aware sizing (TCO): how-to/tco-sizing.md
      - The fuel-cost Pareto front: how-to/pareto-front.md
      - Several cycles in one study: how-to/multi-cycle-study.md
      - The Python client: how-to/python-client.md
      - The dashboard: how-to/dashboard.md
  - Reference:
      - hevsize-engine (offline tool): reference/hevsize-engine.md
      - hevsize (client): reference/hevsize.md
      - hevsize-server: reference/hevsize-server.md
      - Study spec: reference/study-spec.md
      - Drive-cycle CSV: reference/drive-cycle-csv.md
      - Design variables: reference/design-variables.md
      - Evaluations and trajectory tables: reference/tables.md
      - Model profiles: reference/model-profiles.md
      - Model specification: model-spec.md
      - gRPC API: reference/grpc-api.md
      - Dashboard HTTP API: reference/http-api.md
      - Report figures: reference/figures.md
      - Metrics: reference/metrics.md
      - Errors and exit codes: reference/errors.md
      - Environment variables: reference/environment.md
  - Operations:
      - Deploy: operations/deploy.md
      - Security: operations/security.md
      - Backup and recovery: operations/backup-and-recovery.md
      - Upgrade: operations/upgrade.md
      - Troubleshooting: operations/troubleshooting.md
  - Design notes:
      - Architecture: design/architecture.md
      - The model: design/model.md
      - The DP (inner loop): design/dp.md
      - Causal controllers: design/control.md
      - The sizing study (outer loop): design/study.md
      - The store: design/store.md
      - Scale-out: design/scale-out.md
      - The dashboard: design/dashboard.md
      - Reliability: design/reliability.md
      - Testing: design/testing.md
  - Benchmarks:
      - Overview: benchmarks/index.md
      - DP convergence: benchmarks/dp-convergence.md
      - DP boundary bias: benchmarks/dp-boundary-bias.md
      - Numerical diffusion: benchmarks/numerical-diffusion.md
      - Grid error estimate: benchmarks/grid-error-estimate.md
      - Held-out designs: benchmarks/held-out-designs.md
      - Span refinement: benchmarks/span-refinement.md
      - DP speed: benchmarks/dp-speed.md
      - DP kernel speed: benchmarks/dp-kernel-speed.md
      - Cubic cost-to-go speed: benchmarks/cubic-cost-to-go-speed.md
      - "DP threads: barrier": benchmarks/dp-threads-barrier.md
      - "DP threads: setup": benchmarks/dp-threads-setup.md
      - The default study: benchmarks/default-study.md
      - Multi-start and the near-optimal set: benchmarks/multi-start.md
      - C-WTVC study (paper-2012): benchmarks/cwtvc-study.md
      - Cost, TCO and Pareto studies: benchmarks/cost-and-pareto.md
      - Battery wear and the TCO (hevsize-2027): benchmarks/battery-wear.md
      - ECMS and rules against the DP: benchmarks/ecms.md
      - Multi-cycle study: benchmarks/multi-cycle-study.md
      - Server latency: benchmarks/server-latency.md
      - 1 000 open watches: benchmarks/watch-load.md
      - Memory after load: benchmarks/memory.md
      - Scale-out scaling: benchmarks/scaling.md
      - Study admission: benchmarks/study-admission.md
      - Dashboard: benchmarks/dashboard.md
      - Figure rendering: benchmarks/figures-rendering.md
      - Reliability review: benchmarks/reliability.md
