#!/usr/bin/env python3
"""Does CMA-ES reach a deterministic task's success threshold in fewer environment steps than
ncp's random search? A probe, not a method of ncp: full-covariance CMA-ES (Hansen's standard
settings) on the circuit's parameters scaled to [0, 1] by their search bounds, from the task's
circuit with the same kind of symmetry-breaking noise, a candidate outside the box evaluated at
its clipped point minus a quadratic penalty. One episode per evaluation, so it suits the
deterministic parking tasks only.

    PYTHONPATH=build/python python3 bench/cmaes_probe.py TASK SEED EVALUATIONS SIGMA0 [LAMBDA]

Prints every 50 generations and ends with a RESULT line: best return, evaluations and
environment steps until the threshold was first reached (None: never). docs/training.md
("What did not help") records what it measured.
"""
import sys

import numpy as np

import ncp


def main(task_name, seed, budget, sigma0, lam=0):
    task = ncp.load_task(task_name)
    circuit = task.load_circuit()
    lo, hi = (np.asarray(b, float) for b in circuit.parameter_bounds)
    span = hi - lo
    n = len(lo)
    rng = np.random.default_rng(seed)

    def episode_return(u):
        circuit.parameters = list(np.clip(lo + u * span, lo, hi))
        return ncp.evaluate(task, circuit, episodes=1, seed=1).mean

    def fitness(u):
        inside = np.clip(u, 0, 1)
        return episode_return(inside) - 10 * np.sum((u - inside) ** 2)

    u0 = (np.asarray(circuit.parameters, float) - lo) / span
    mean = np.clip(u0 + rng.normal(0, 0.02, n), 0, 1)
    lam = lam or 4 + int(3 * np.log(n))
    mu = lam // 2
    weights = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    weights /= weights.sum()
    mueff = 1 / (weights**2).sum()
    cs = (mueff + 2) / (n + mueff + 5)
    ds = 1 + 2 * max(0, np.sqrt((mueff - 1) / (n + 1)) - 1) + cs
    cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
    c1 = 2 / ((n + 1.3) ** 2 + mueff)
    cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
    chi_n = np.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
    sigma, C, B, D = sigma0, np.eye(n), np.eye(n), np.ones(n)
    pc, ps = np.zeros(n), np.zeros(n)
    best, evaluations, generation, first = fitness(mean), 1, 0, None
    while evaluations < budget:
        y = rng.normal(size=(lam, n)) * D @ B.T
        f = np.array([fitness(mean + sigma * yi) for yi in y])
        evaluations += lam
        generation += 1
        order = np.argsort(-f)
        best = max(best, f[order[0]])
        if first is None and best >= task.success_threshold:
            first = evaluations
        y_mu = y[order[:mu]]
        y_w = weights @ y_mu
        mean = mean + sigma * y_w
        ps = (1 - cs) * ps + np.sqrt(cs * (2 - cs) * mueff) * (B @ np.diag(1 / D) @ B.T) @ y_w
        h = np.linalg.norm(ps) / np.sqrt(1 - (1 - cs) ** (2 * generation)) / chi_n < 1.4 + 2 / (n + 1)
        pc = (1 - cc) * pc + h * np.sqrt(cc * (2 - cc) * mueff) * y_w
        C = ((1 - c1 - cmu) * C + c1 * (np.outer(pc, pc) + (1 - h) * cc * (2 - cc) * C)
             + cmu * (y_mu.T * weights) @ y_mu)
        sigma *= np.exp((cs / ds) * (np.linalg.norm(ps) / chi_n - 1))
        if generation % 5 == 0:
            C = np.triu(C) + np.triu(C, 1).T
            eigenvalues, B = np.linalg.eigh(C)
            D = np.sqrt(np.maximum(eigenvalues, 1e-20))
        if generation % 50 == 0:
            print(f"generation {generation} evaluations {evaluations} best {best:.3f} sigma {sigma:.4f}",
                  flush=True)
    steps = None if first is None else first * task.horizon
    print(f"RESULT task {task_name} seed {seed} sigma0 {sigma0} lambda {lam} best {best:.4f} "
          f"first_success_evaluations {first} steps {steps}")


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) not in (4, 5):
        sys.exit(__doc__)
    main(args[0], int(args[1]), int(args[2]), float(args[3]), int(args[4]) if len(args) == 5 else 0)
