#!/usr/bin/env bash
# Validates the manifests here against the Kubernetes JSON schemas, offline
# (kubernetes-validate ships them), in strict mode: unknown fields fail.
# Usage: deploy/kubernetes/validate.sh [KUBERNETES_VERSION]   (default 1.30.0)
set -euo pipefail
cd "$(dirname "$0")"
version="${1:-${KUBERNETES_VERSION:-1.30.0}}"

if ! command -v kubernetes-validate >/dev/null 2>&1; then
    python3 -m pip install --quiet --disable-pip-version-check kubernetes-validate
fi

# Every manifest but kustomization.yaml, which is kustomize's, not the API's.
manifests=()
for file in *.yaml; do
    [ "$file" = kustomization.yaml ] && continue
    manifests+=("$file")
done

# Every manifest must also be listed in kustomization.yaml.
for file in "${manifests[@]}"; do
    if ! grep -Eq "^[[:space:]]*-[[:space:]]*${file}[[:space:]]*$" kustomization.yaml; then
        echo "validate.sh: $file is not listed in kustomization.yaml" >&2
        exit 1
    fi
done

echo "kubernetes-validate $(kubernetes-validate --version 2>&1), Kubernetes $version, strict"
kubernetes-validate --strict --kubernetes-version "$version" "${manifests[@]}"
