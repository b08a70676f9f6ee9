# The cheapest quad/tri run of each rule (and selective's) that reaches a baseline's quality at the joint
# tolerance, from a suite's summary.csv: python3 best.py summary.csv [tolerance, e.g. 0.100000]
import csv,sys
rows=list(csv.DictReader(open(sys.argv[1])))
tol=sys.argv[2] if len(sys.argv)>2 else None
out={}
for r in rows:
    if r['metric']!='joint' or r['met']!='true': continue
    if tol and r['tolerance']!=tol: continue
    c=r['curve']
    rule='selective' if 'selective' in c else 'straddle' if 'straddle' in c else 'support' if 'support' in c else 'parent' if 'parent' in c else c
    if rule not in ('selective','straddle','support','parent'): continue
    k=(r['scene'],r['baseline'],r['tolerance'],rule)
    v=float(r['ray_ratio'])
    if k not in out or v<out[k][0]: out[k]=(v,c,r['threshold'],r['confirmed'],r['within_reference_floor'],r['at_sweep_end'])
for k in sorted(out): print(k, round(out[k][0],3), out[k][1:])
