import csv,sys
def best(p):
    out={}
    for r in csv.DictReader(open(p)):
        if r['metric']!='joint' or r['met']!='true': continue
        if r['tolerance']!='0.100000': continue
        c=r['curve']
        if not (c.startswith('quad') or c.startswith('tri')): continue
        k=(r['scene'],r['baseline'],c)
        out[k]=(float(r['ray_ratio']),r['threshold'],r['confirmed'],r['within_reference_floor'],r['decided_ray_ratio'])
    return out
a=best(sys.argv[1]); b=best(sys.argv[2])
for k in sorted(set(a)|set(b)):
    fa=a.get(k); fb=b.get(k)
    f=lambda x: 'never' if x is None else '%.3f τ%s%s dec %s'%(x[0],x[1][:5],' ≈floor' if x[3]=='true' else '',x[4][:5])
    print(k[0].ljust(8),k[1].ljust(9),k[2][:38].ljust(38),'off',f(fa).ljust(30),'on',f(fb))
