#!/bin/bash
# Each deliberately broken build of the Riemann dissipation, and what test_sim_riemann printed.
# Run from the repository root with a configured build/ (restores the sources after each).
set -u
mutate() { # name file sed-expression
    echo "== mutant: $1 ($2: sed '$3')"
    sed -i "$3" "$2"
    git diff --stat -- "$2" | head -1
    cmake --build build -j2 --target test_sim_riemann >/dev/null 2>&1 || echo "build failed"
    build/bin/test_sim_riemann 2>&1 | grep -E "FAIL|checks"
    git checkout -q -- "$2"
}
mutate "eta doubled in the pair term" sim/wcsph.c 's/    float beta = fc->eta \* du;/    float beta = 2.0f * fc->eta * du;/'
mutate "default eta 6 (doubled)" sim/sph.c 's/    p->riemann_eta = 3.0f;/    p->riemann_eta = 6.0f;/'
mutate "du's sign flipped" sim/wcsph.c 's|    float du = -vr / sqrtf(r2);|    float du = vr / sqrtf(r2);|'
mutate "the limiter's cap at c removed" sim/wcsph.c 's|    beta = beta > fc->c ? fc->c : beta;|    /* cap removed */|'
mutate "the pgrad path's sign flipped" sim/wcsph_pgrad.c 's|cv = -mj \* g \* 0.5f|cv = mj * g * 0.5f|'
mutate "the scene's dissipation dropped" sim/scene_build.c 's|        pp->dissipation = (sph_dissipation)sc->dissipation;|        ;|'
echo "== unbroken build"
cmake --build build -j2 --target test_sim_riemann >/dev/null 2>&1 || echo "build failed"
build/bin/test_sim_riemann 2>&1
