import warnings, itertools, time
warnings.simplefilter("ignore")
from bvp_chute import ModelOptions, SolverOptions, solve
from bvp_chute.scenes import BUILTIN
names = [n for n in sorted(BUILTIN)]
for br, bl, gp in [("inverse","d","sigma0_over_d"), ("linear","d","sigma0_over_d"), ("sqrt2_up","d","sigma0_over_d"), ("inverse","d","sigma0_over_sigma"), ("linear","sigma","sigma0_over_sigma")]:
    m = ModelOptions(b_reading=br, b_length=bl, g2_prefactor=gp)
    ok = []
    t = time.perf_counter()
    for n in names:
        sc = BUILTIN[n].with_(model=m)
        if sc.holdup is None:
            sc = sc.with_(height=None, holdup=0.5*sc.height)
        s = solve(sc, SolverOptions(continuation=False))
        if s.success: ok.append(f"{n}({s.regime[0]},H={s.height[1e-3]:.3g},nu={s.mean_nu[1e-3]:.3g})")
    print(br, bl, gp, f"{len(ok)}/{len(names)} solved in {time.perf_counter()-t:.0f}s:", " ".join(ok), flush=True)
