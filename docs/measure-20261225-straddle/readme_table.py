import csv,sys
rows=[r for r in csv.DictReader(open(sys.argv[1])) if r['metric']=='joint' and r['tolerance']=='0.100000']
floors={}
for line in open(sys.argv[2]):
    p=line.split()
    if len(p)>3 and p[1]=='reference:':
        f=line.split('FLIP ')[1].split(',')[0]; d=line.split('PSNR ')[1].split(' dB')[0]
        floors[p[0]]=(f,d)
def pct(x): return f"{round(100*float(x))} %"
def short(c):
    c=c.replace(' texture cover straddle','').replace(' texture cover support','')
    return c.replace('=','=')
def cross(r):
    if r is None or r['met']!='true': return 'never'
    s=pct(r['ray_ratio'])
    if r['within_reference_floor']=='true': s+=' ≈floor'
    return s
def decided(r):
    if r is None or r['decided_ray_ratio']=='': return 'none'
    if float(r['decided_threshold'])==0: return '100 % (τ 0)'
    return pct(r['decided_ray_ratio'])
def best(cands, key):
    m=[r for r in cands if r['met']=='true']
    return min(m,key=lambda r: float(r['ray_ratio'])) if m else None
def bestdec(cands):
    m=[r for r in cands if r['decided_ray_ratio']!='']
    return min(m,key=lambda r: float(r['decided_ray_ratio'])) if m else None
scenes=[]
for r in rows:
    if r['scene'] not in scenes: scenes.append(r['scene'])
print('| scene (floor FLIP / PSNR) | ≈ rgss: best adaptive at its crossing | decided | N-rooks 8 | N-rooks 16 | selective N=8 | ≈ ssaa S=2: best adaptive at its crossing | decided | N-rooks 8 | N-rooks 16 | selective N=8 |')
print('|---|---|---|---|---|---|---|---|---|---|---|')
for sc in scenes:
    cells=[f"{sc} ({floors[sc][0]} / {floors[sc][1]} dB)"]
    for b in ['rgss','ssaa S=2']:
        rs=[r for r in rows if r['scene']==sc and r['baseline']==b]
        ad=[r for r in rs if r['method'] in('quad','tri')]
        bb=best(ad,None)
        cells.append(f"{short(bb['curve'])} τ {float(bb['threshold']):.2g}: **{cross(bb)}**" if bb else 'never')
        bd=bestdec(ad)
        if bd is None: cells.append('none')
        elif float(bd['decided_threshold'])==0: cells.append('100 % (τ 0)')
        else: cells.append(f"{short(bd['curve'])} τ {float(bd['decided_threshold']):.2g}: {pct(bd['decided_ray_ratio'])}")
        for pat in ['nrooks8','nrooks16']:
            c=[r for r in ad if pat in r['curve']]
            cells.append(f"{cross(best(c,None))} / {decided(bestdec(c))}")
        sel=[r for r in rs if 'selective' in r['curve']]
        cells.append(f"{cross(best(sel,None))} / {decided(bestdec(sel))}")
    print('| '+' | '.join(cells)+' |')
