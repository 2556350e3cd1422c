#!/usr/bin/env python3
# Coefficients of the engine's exp (src/engine/kernel_impl.hpp): run as
#   python3 bench/exp_coefficients.py DEGREE [TABLE]
# (needs mpmath). Prints the minimax error and the double coefficients in hex.
# Minimax (relative error) polynomial for 2^(f/TABLE) on f in [-1/2, 1/2] by the Remez
# exchange algorithm (TABLE = 1: 2^f itself; the engine uses TABLE = 16 with a table of
# 2^(i/16)).
import sys
from mpmath import mp, mpf, matrix, lu_solve, cos, pi, findroot, diff
mp.dps = 60
def remez(d, iters=30):
    a, b = mpf(-0.5), mpf(0.5)
    n = d + 2
    xs = [ (a+b)/2 + (b-a)/2*cos(pi*(n-1-i)/(n-1)) for i in range(n)]
    f = lambda x: mp.power(2, x / table)
    for _ in range(iters):
        A = matrix(n, n); rhs = matrix(n, 1)
        for i, x in enumerate(xs):
            for j in range(d+1): A[i, j] = x**j
            A[i, d+1] = (-1)**i * f(x)  # relative error weight
            rhs[i] = f(x)
        sol = lu_solve(A, rhs)
        c = [sol[j] for j in range(d+1)]
        err = lambda x: (sum(c[j]*x**j for j in range(d+1)) - f(x))/f(x)
        # locate extrema of err on a fine grid, refine
        grid = [a + (b-a)*k/4000 for k in range(4001)]
        vals = [err(x) for x in grid]
        ext = [grid[0]]
        for k in range(1, 4000):
            if (vals[k]-vals[k-1])*(vals[k+1]-vals[k]) <= 0: ext.append(grid[k])
        ext.append(grid[-1])
        if len(ext) != n: break
        xs = ext
    return c, max(abs(v) for v in vals)
d = int(sys.argv[1])
table = int(sys.argv[2]) if len(sys.argv) > 2 else 1
c, e = remez(d)
cd = [float(x) for x in c]
# error with double coefficients, evaluated exactly
import fractions
worst = 0
for k in range(20001):
    x = mpf(-0.5) + mpf(k)/20000
    p = sum(mpf(cd[j])*x**j for j in range(d+1))
    worst = max(worst, abs(p/mp.power(2,x/table)-1))
print(f"degree {d}: minimax rel err {float(e):.3e}, with double coefficients {float(worst):.3e}")
for x in cd: print(f"  {x.hex()},  // {x!r}")
