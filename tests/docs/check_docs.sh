#!/usr/bin/env bash
# The documentation check: every docs page a source file names exists, the
# MkDocs site builds with --strict (every internal link resolves to a page or
# a file of docs/), and every #anchor of those references and of the pages'
# own links names a heading that exists.
#
#   bash tests/docs/check_docs.sh REPO_ROOT
#
# References are what source comments write to point at a page: a path that
# starts with docs/ and ends in .md, optionally followed by #anchor, in the
# source and config files of engine/ api/ server/ client/ figures/ tools/
# proto/ deploy/ tests/ cmake/ and CMakeLists.txt. A docs/ inside a longer
# path (../shared/docs/..., mydocs/...) is not a reference to this site.
# tests/docs/fixtures/ holds the trees that the check's own tests break on
# purpose: it is not searched.
#
# Exit 0: all good (one summary line); 1: a reference or a link is broken
# (each named, file:line); 2: bad usage; 77: mkdocs is not installed (CTest:
# skipped), after the reference check, which needs no mkdocs.
set -euo pipefail

if [ $# -ne 1 ] || [ ! -f "$1/mkdocs.yml" ]; then
  echo "usage: $0 REPO_ROOT (the directory of mkdocs.yml)" >&2
  exit 2
fi
ROOT="$(cd "$1" && pwd)"
cd "$ROOT"

# (b) References from the sources to docs pages.
dirs=()
for d in engine api server client figures tools proto deploy tests cmake; do
  if [ -d "$d" ]; then dirs+=("$d"); fi
done
files=()
if [ ${#dirs[@]} -gt 0 ]; then
  while IFS= read -r f; do files+=("$f"); done < <(
    find "${dirs[@]}" -path tests/docs/fixtures -prune -o -type f \( -name '*.h' -o -name '*.cc' -o -name '*.proto' -o -name '*.py' -o -name '*.js' \
      -o -name '*.sh' -o -name '*.cmake' -o -name '*.txt' -o -name '*.yaml' -o -name '*.yml' -o -name '*.mjs' \) -print |
      LC_ALL=C sort)
fi
if [ -f CMakeLists.txt ]; then files+=(CMakeLists.txt); fi

# file:line:reference, one per reference (a line may hold several).
refs=()
if [ ${#files[@]} -gt 0 ]; then
  while IFS= read -r r; do refs+=("$r"); done < <(
    grep -HnoE '(^|[^A-Za-z0-9_./-])docs/[A-Za-z0-9_./-]+\.md(#[A-Za-z0-9_-]+)?' "${files[@]}" 2>/dev/null |
      sed -E 's/^([^:]*:[0-9]+:)[^d]?(docs\/)/\1\2/' || true)
fi

missing=0
pages=()
anchored=()
for r in ${refs[@]+"${refs[@]}"}; do
  where="${r%:*}"            # file:line
  target="${r##*:}"          # the page, or the page#anchor
  page="${target%%#*}"
  if [ ! -f "$page" ]; then
    echo "check_docs: $where: $page does not exist" >&2
    missing=$((missing + 1))
    continue
  fi
  pages+=("$page")
  if [ "$page" != "$target" ]; then anchored+=("$where $target"); fi
done
if [ "$missing" -gt 0 ]; then
  echo "check_docs: $missing reference(s) to missing docs pages" >&2
  exit 1
fi
n_refs=${#pages[@]}
n_pages=0
if [ "$n_refs" -gt 0 ]; then n_pages=$(printf '%s\n' "${pages[@]}" | LC_ALL=C sort -u | wc -l); fi

# (a) The site.
if ! command -v mkdocs >/dev/null 2>&1; then
  echo "check_docs: $n_refs references to $n_pages pages exist; mkdocs not installed: skipped" \
    "(apt-get install mkdocs)"
  exit 77
fi
site="$(mktemp -d)"
trap 'rm -rf "$site"' EXIT
if ! log="$(mkdocs build --strict -f "$ROOT/mkdocs.yml" -d "$site" 2>&1)"; then
  printf '%s\n' "$log" >&2
  echo "check_docs: mkdocs build --strict failed" >&2
  exit 1
fi

# Anchors: of the source references, and of the pages' own links (mkdocs 1.4
# checks the pages, not the headings).
anchors_file="$(mktemp)"
trap 'rm -rf "$site" "$anchors_file"' EXIT
printf '%s\n' ${anchored[@]+"${anchored[@]}"} > "$anchors_file"
python3 - "$ROOT/docs" "$site" "$anchors_file" <<'PY'
import os, re, sys

docs, site, anchors_file = sys.argv[1], sys.argv[2], sys.argv[3]


def html_of(md):  # docs-relative .md path -> the built page (either URL style)
    stem = md[:-3]
    for cand in (stem + ".html", os.path.join(stem, "index.html"),
                 os.path.join(os.path.dirname(stem), "index.html") if os.path.basename(stem) in ("index", "README") else ""):
        if cand and os.path.isfile(os.path.join(site, cand)):
            return os.path.join(site, cand)
    return None


ids = {}
def ids_of(md):
    if md not in ids:
        page = html_of(md)
        ids[md] = set(re.findall(r'\bid="([^"]+)"', open(page, encoding="utf-8").read())) if page else None
    return ids[md]


bad = []
for line in open(anchors_file, encoding="utf-8"):
    line = line.strip()
    if not line:
        continue
    where, target = line.rsplit(" ", 1)
    page, anchor = target.split("#", 1)
    found = ids_of(os.path.relpath(page, "docs"))
    if found is None or anchor not in found:
        bad.append("%s: %s: no heading with the anchor #%s" % (where, page, anchor))

for root, _, names in os.walk(docs):
    for name in sorted(names):
        if not name.endswith(".md"):
            continue
        src = os.path.join(root, name)
        rel = os.path.relpath(src, docs)
        text = open(src, encoding="utf-8").read()
        text = re.sub(r"```.*?```", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
        for lineno, line in enumerate(text.split("\n"), 1):
            for m in re.finditer(r"\]\(([^)\s]+)\)", line):
                link = m.group(1)
                if re.match(r"^[a-z]+:", link) or "#" not in link:
                    continue
                path, anchor = link.split("#", 1)
                target = os.path.normpath(os.path.join(os.path.dirname(rel), path)) if path else rel
                if not target.endswith(".md"):
                    continue
                found = ids_of(target)
                if found is None or anchor not in found:
                    bad.append("docs/%s:%d: %s: no heading with the anchor #%s" % (rel, lineno, link, anchor))
for b in bad:
    print("check_docs: " + b, file=sys.stderr)
sys.exit(1 if bad else 0)
PY

echo "check_docs: $n_refs references to $n_pages pages resolve; mkdocs build --strict passed"
