"""CMA-ES (Hansen's, full or separable) on a task's circuit parameters, scored through
ncp.evaluate_population / ncp.evaluate: how many environment steps a population-based search
needs until one of its circuits meets the trainer's criterion (docs/results.md, "CMA-ES").

    PYTHONPATH=build/python /usr/bin/python3 bench/cmaes_probe.py TASK SEED \
        [full|sep] [SIGMA0] [LAMBDA] [MAX_ESTIMATES] [THRESHOLD] [N:K]

The search runs in coordinates scaled per parameter kind (a unit step is about the middle of
the kind's perturbation range in spec/search.md) from the task's untrained circuit; samples
outside the bounds are clipped and the clipped points update the distribution. Every
generation whose best estimate reaches THRESHOLD (and every 15th generation, with the mean)
is checked as the trainer checks an agent: its evaluation (1 episode on a task of at most 400
steps, as parking's deterministic one; 50 fresh episodes otherwise), whose steps count too.
(The fifth session's probe, full covariance only, parameters scaled to [0, 1] by their bounds,
parking only, is `git show 6c349be:bench/cmaes_probe.py`: docs/training.md.)
LAMBDA 0: 4 + floor(3 ln n); N:K the estimates' rollouts and the worst K averaged (default
the task's objective). Prints one line: solved at how many estimates and steps.
"""

import sys

import numpy as np

import ncp

task_name, seed = sys.argv[1], int(sys.argv[2])
variant = sys.argv[3] if len(sys.argv) > 3 else "sep"
sigma = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
lam = int(sys.argv[5]) if len(sys.argv) > 5 else 0
budget = int(sys.argv[6]) if len(sys.argv) > 6 else 6000
threshold = float(sys.argv[7]) if len(sys.argv) > 7 else -1.0
estimate = sys.argv[8] if len(sys.argv) > 8 else ""  # N:K, the estimates' rollouts and filter
if variant not in ("full", "sep"):
    sys.exit(f"cmaes_probe.py: variant must be full or sep, not {variant!r}")

task = ncp.load_task(task_name)
rollouts, kept = map(int, estimate.split(":")) if estimate else (task.rollouts, task.filter)
circuit = ncp.population_circuit(task)
low, high = circuit.parameter_bounds
unit = {"w": 0.2, "sigma": 0.03, "vleak": 1.5, "gleak": 0.25, "cm": 0.05}
scale = np.array([unit[k] for k in circuit.parameter_kinds])
x0 = circuit.parameters.copy()
n = x0.size
rng = np.random.default_rng(seed)

lam = lam or 4 + int(3 * np.log(n))
mu = lam // 2
weights = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
weights /= weights.sum()
mueff = 1 / (weights**2).sum()
cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
cs = (mueff + 2) / (n + mueff + 5)
c1 = 2 / ((n + 1.3) ** 2 + mueff)
cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
if variant == "sep":  # Ros & Hansen 2008: a diagonal covariance learns (n + 2) / 3 times faster
    c1 *= (n + 2) / 3
    cmu = min(1 - c1, cmu * (n + 2) / 3)
damps = 1 + 2 * max(0, np.sqrt((mueff - 1) / (n + 1)) - 1) + cs
chi_n = np.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))

mean = np.zeros(n)
pc, ps = np.zeros(n), np.zeros(n)
variances = np.ones(n)  # sep
cov, basis, axes, decomposed_at = np.eye(n), np.eye(n), np.ones(n), 0  # full
estimates, steps, generation = 0, 0, 0


def to_theta(z):
    return np.clip(x0 + z * scale, low, high)


def with_parameters(theta):
    circuit.parameters = theta
    return circuit


def score(thetas):
    """The trainer's objective per row (mean of the worst k of N) and the steps run."""
    if task.horizon <= 400:  # parking: one deterministic episode that runs to its horizon
        return ncp.evaluate_population(task, thetas, seed=seed * 100000 + generation), len(thetas) * task.horizon
    values, run = np.empty(len(thetas)), 0
    for j, theta in enumerate(thetas):
        r = ncp.evaluate(task, with_parameters(theta), episodes=rollouts,
                         seed=seed * 10**7 + generation * 100 + j)
        values[j] = np.sort(r.returns)[:kept].mean()
        run += int(np.sum(r.steps))
    return values, run


def passes(theta):
    """The trainer's criterion: an evaluation on fresh episodes at the threshold."""
    r = ncp.evaluate(task, with_parameters(theta), episodes=1 if task.horizon <= 400 else 50,
                     seed=seed * 10**7 + 99 * 10**5 + generation)
    return r.mean >= threshold, int(np.sum(r.steps))


best = -np.inf
while estimates < budget:
    generation += 1
    z = rng.standard_normal((lam, n))
    y = z * np.sqrt(variances) if variant == "sep" else (z * axes) @ basis.T
    thetas = to_theta(mean + sigma * y)
    y = ((thetas - x0) / scale - mean) / sigma  # the clipped points, as sampled
    f, run = score(thetas)
    estimates += lam
    steps += run
    order = np.argsort(-f)
    best = max(best, f[order[0]])
    if f[order[0]] >= threshold or generation % 15 == 0:
        solved, run = passes(thetas[order[0]] if f[order[0]] >= threshold else to_theta(mean))
        steps += run
        if solved:
            print(f"{task_name} seed {seed} {variant} sigma0 {sys.argv[4] if len(sys.argv) > 4 else 1.0} "
                  f"lambda {lam}: solved at {estimates} estimates, {steps:.3g} steps, generation {generation}")
            sys.exit(0)
    selected = y[order[:mu]]
    step = weights @ selected
    mean = (np.clip(x0 + (mean + sigma * step) * scale, low, high) - x0) / scale
    if variant == "sep":
        ps = (1 - cs) * ps + np.sqrt(cs * (2 - cs) * mueff) * step / np.sqrt(variances)
    else:
        ps = (1 - cs) * ps + np.sqrt(cs * (2 - cs) * mueff) * (basis @ ((basis.T @ step) / axes))
    hsig = np.linalg.norm(ps) / np.sqrt(1 - (1 - cs) ** (2 * generation)) / chi_n < 1.4 + 2 / (n + 1)
    pc = (1 - cc) * pc + hsig * np.sqrt(cc * (2 - cc) * mueff) * step
    if variant == "sep":
        variances = ((1 - c1 - cmu) * variances + c1 * (pc**2 + (1 - hsig) * cc * (2 - cc) * variances)
                     + cmu * (weights @ selected**2))
    else:
        cov = ((1 - c1 - cmu) * cov + c1 * (np.outer(pc, pc) + (1 - hsig) * cc * (2 - cc) * cov)
               + cmu * (selected.T * weights) @ selected)
        if generation - decomposed_at > lam / (c1 + cmu) / n / 10:
            decomposed_at = generation
            cov = np.triu(cov) + np.triu(cov, 1).T
            eigenvalues, basis = np.linalg.eigh(cov)
            axes = np.sqrt(np.maximum(eigenvalues, 1e-20))
    sigma *= np.exp((cs / damps) * (np.linalg.norm(ps) / chi_n - 1))
print(f"{task_name} seed {seed} {variant}: not solved in {estimates} estimates ({steps:.3g} steps), "
      f"best estimate {best:.3f}")
