#!/bin/bash
# prep11-sum.sh PREFIX: per run (PREFIX-*.csv), medians of frames 2..5: render, prep, GL, fetch, viewer CPU, and pieces wall/cpu
for f in "$@"; do
awk -F, -v name="$(basename $f .csv)" '
 function med(a, n,   i, j, t) { for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j - 1] > a[j]; j--) { t = a[j]; a[j] = a[j - 1]; a[j - 1] = t }; return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
 NR==1{for(i=1;i<=NF;i++)c[$i]=i;next}
 $c["frame"]<2{next}
 {m++; w[m]=$c["ms_wall"]; p[m]=$c["ms_prep"]; g[m]=$c["ms_gl"]; fe[m]=$c["ms_fetch"]; cp[m]=$c["cpu_ms"];
  pc=0; for(q in P) ; split("hash nodes grid fill merge upload cull sort boxes other",P," ");
  s=0; for(q=1;q<=10;q++) s+=$c["pcpu_" P[q]]; pcs[m]=s; fw[m]=$c["prep_fill"]; fc[m]=$c["pcpu_fill"]; gw[m]=$c["prep_grid"]; gc[m]=$c["pcpu_grid"]; sw[m]=$c["prep_sort"]+$c["prep_boxes"]; sc[m]=$c["pcpu_sort"]+$c["pcpu_boxes"]}
 END{printf "%-16s render %5.0f prep %5.0f GL %5.0f fetch %5.0f viewerCPU %5.0f | prepCPU %5.0f | grid %5.1f/%5.1f fill %5.1f/%5.1f sort+boxes %5.1f/%5.1f\n", name, med(w,m), med(p,m), med(g,m), med(fe,m), med(cp,m), med(pcs,m), med(gw,m), med(gc,m), med(fw,m), med(fc,m), med(sw,m), med(sc,m)}' "$f"
done
