# Selective runs no quad/tri run of the given rules dominates (rays <=, FLIP <= 1.1x, PSNR >= -0.5 dB),
# from a suite's per-scene results: python3 front.py DIR scene,scene (DIR/<scene>/results.csv or DIR/<scene>-results.csv)
import csv,sys
d=sys.argv[1]
for scene in sys.argv[2].split(','):
    import os
    path=f'{d}/{scene}/results.csv'
    rows=list(csv.DictReader(open(path if os.path.exists(path) else f'{d}/{scene}-results.csv')))
    sel=[r for r in rows if r['method']=='selective']
    for rules in (('support',),('straddle',),('support','straddle')):
        ad=[r for r in rows if r['method'] in('quad','tri') and r['rule'] in rules]
        bad=[]
        for s in sel:
            sr,sf,sp=float(s['rays_per_pixel']),float(s['flip_mean']),float(s['psnr'])
            if not any(float(a['rays_per_pixel'])<=sr and float(a['flip_mean'])<=sf*1.1 and float(a['psnr'])>=sp-0.5 for a in ad):
                bad.append((s['threshold'],round(sr,2),sf,sp))
        print(scene,rules,'undominated selective runs:',len(bad),'of',len(sel),bad[:3])
