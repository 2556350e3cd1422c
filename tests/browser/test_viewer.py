"""`ncp view` in a real browser (docs/viewer.md): headless chromium through chromedriver, spoken
to over the W3C WebDriver protocol with the standard library alone (webdriver.py).

Run by ctest (label `browser`) as
    python3 test_viewer.py --ncp build/ncp --source-dir . --out-dir build/browser-test
and skipped (exit 77) only when chromium or chromedriver is not installed
(scripts/install-deps.sh installs both). Screenshots stay in --out-dir to look at."""

import argparse
import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import webdriver  # noqa: E402

SKIP = 77
checks = {"passed": 0, "failed": 0}


def check(condition, what):
    if condition:
        checks["passed"] += 1
    else:
        checks["failed"] += 1
        print("FAILED: " + what, flush=True)


def ncp(binary, *args):
    result = subprocess.run([binary, *args], capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError("ncp %s failed: %s" % (" ".join(args), result.stderr.strip()))
    return result.stdout


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], [r for r in rows[1:] if r]
    neurons = header[header.index("training_reward") + 1:]
    first = header.index("training_reward") + 1
    return neurons, [{n: float(r[first + k]) for k, n in enumerate(neurons)} for r in body]


def read_circuit(path):
    """Neurons (name -> {cm, gleak, vleak}) and synapses (source, target, kind) of a .ncp file."""
    neurons, synapses = {}, []
    for line in pathlib.Path(path).read_text().splitlines():
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if words[0] == "neuron":
            values = dict(w.split("=", 1) for w in words[3:] if "=" in w)
            neurons[words[1]] = {k: float(values[k]) for k in ("cm", "gleak", "vleak")}
        elif words[0] in ("excitatory", "inhibitory", "gap_junction"):
            synapses.append((words[1], words[2], words[0]))
    return neurons, synapses


def write_analysis(path, task, neurons, synapses):
    """A made-up analysis of the circuit, in the schema `ncp analyze` writes."""
    effect = lambda k: {"mean": 100.0 - 7 * k, "std": 1.5, "change": -7.0 * k}
    analysis = {
        "task": task, "circuit": "trained", "episodes": 4, "seed": 1,
        "baseline": {"mean": 100.0, "std": 2.0},
        "neurons": [dict(neuron=n, **effect(k)) for k, n in enumerate(neurons)],
        "synapses": [dict(source=s, target=t, kind=kind, **effect(k % 5))
                     for k, (s, t, kind) in enumerate(synapses)],
    }
    pathlib.Path(path).write_text(json.dumps(analysis))


def page_errors(browser):
    return [e for e in browser.browser_log() if e.get("level") in ("SEVERE", "ERROR")]


def load(browser, page):
    begin = time.time()
    browser.open(pathlib.Path(page).resolve().as_uri())
    ready = browser.run("return document.body.dataset.ready === '1';")
    stats = browser.run("return window.ncpView ? window.ncpView.stats() : null;")
    return ready, stats, time.time() - begin


def pendulum_page(binary, source, out):
    """The page of an episode of the TW circuit trained for the roboschool pendulum, with a
    made-up analysis; also the trace's neurons and rows, and the circuit's parameters."""
    trace = out / "invpend.csv"
    ncp(binary, "trace", "invpend-roboschool", "--circuit", "trained", "--seed", "3",
        "--out", str(trace))
    names, rows = read_trace(trace)
    circuit, synapses = read_circuit(source / "circuits/trained-invpend-roboschool.ncp")
    analysis = out / "invpend-analysis.json"
    write_analysis(analysis, "invpend-roboschool", list(circuit), synapses)
    page = out / "invpend.html"
    ncp(binary, "view", "invpend-roboschool", "--circuit", "trained", "--trace", str(trace),
        "--analysis", str(analysis), "--out", str(page))
    print("page: %s, %.0f KiB, %d steps" % (page, page.stat().st_size / 1024, len(rows)))
    return page, names, rows, circuit, synapses


def check_loading(browser, page, rows):
    # Ready within 1 s of the navigation's start: the best of three loads, since a test run
    # shares the machine with others (the first load also starts the browser's renderer).
    loads = []
    for _ in range(3):
        ready, stats, seconds = load(browser, page)
        check(ready and stats is not None, "the page sets data-ready")
        loads.append(stats["loadMs"])
        print("ready %.0f ms after the navigation started (its script %.0f ms), %.2f s with the "
              "driver" % (stats["loadMs"], stats["scriptMs"], seconds))
    check(min(loads) < 1000, "ready in under 1 s (%s ms)" % loads)
    check(page_errors(browser) == [], "no console error on load")
    state = browser.run("return window.ncpView.state();")
    check(state["steps"] == len(rows), "steps %s == %d" % (state["steps"], len(rows)))


def check_seeking(browser, names, rows):
    """At a few steps, the state and the numbers shown are the trace's."""
    for step in sorted({0, 1, 17, len(rows) // 2, len(rows) - 1}):
        browser.run("window.ncpView.seek(arguments[0]);", step)
        state = browser.run("return window.ncpView.state();")
        shown = browser.run(
            "const out = {}; for (const e of document.querySelectorAll('[data-neuron-value]'))"
            " out[e.dataset.neuronValue] = e.textContent; return out;")
        check(state["step"] == step, "seek(%d) gives step %s" % (step, state["step"]))
        for name in names:
            expected = rows[step][name]
            check(state["potentials"][name] == expected,
                  "step %d %s: state %r == trace %r" % (step, name, state["potentials"][name],
                                                        expected))
            check(abs(float(shown[name]) - expected) <= 0.0005 + 1e-9,
                  "step %d %s: shown %s == trace %.3f" % (step, name, shown[name], expected))


def check_neuron_panel(browser, circuit, synapses):
    """Clicking a neuron shows its parameters and highlights its synapses."""
    neuron = "AVA"
    browser.click('#wiring .neuron[data-neuron="%s"]' % neuron)
    panel = browser.run(
        "const p = document.getElementById('neuron-panel'); const f = {};"
        "for (const e of p.querySelectorAll('[data-field]')) f[e.dataset.field] = e.textContent;"
        "return {neuron: p.dataset.neuron, text: p.textContent, fields: f,"
        " highlighted: document.querySelectorAll('#wiring .synapse.highlight').length};")
    check(panel["neuron"] == neuron, "clicking %s shows it (%r)" % (neuron, panel["neuron"]))
    for key in ("cm", "gleak", "vleak"):
        check(float(panel["fields"].get(key, "nan")) == circuit[neuron][key],
              "%s's %s shown %r" % (neuron, key, panel["fields"].get(key)))
    check(float(panel["fields"].get("tau", "nan")) > 0, "a time constant now is shown")
    linked = sum(1 for s, t, _ in synapses if neuron in (s, t))
    check(panel["highlighted"] == linked, "%d synapses highlighted, %d expected" %
          (panel["highlighted"], linked))


def check_playback(browser, rows):
    """The play button, then the keys: End, Home, the arrows, space."""
    browser.run("window.ncpView.seek(0);")
    browser.click("#play")
    time.sleep(1.0)
    state = browser.run("return window.ncpView.state();")
    stats = browser.run("return window.ncpView.stats();")
    check(state["playing"] and state["step"] > 5, "playing for 1 s advanced to step %s" %
          state["step"])
    print("playing: %.0f frames/s, render %.2f ms mean, %.2f ms slowest" %
          (stats["fps"] or 0, stats["meanRenderMs"], stats["slowestRenderMs"]))
    browser.run("window.ncpView.pause();")

    browser.press("end")
    check(browser.run("return window.ncpView.state().step;") == len(rows) - 1, "End: last step")
    browser.press("home")
    browser.press("right")
    check(browser.run("return window.ncpView.state().step;") == 1, "Home, right arrow: step 1")
    browser.press("left")
    check(browser.run("return window.ncpView.state().step;") == 0, "left arrow: step 0")
    browser.press("space")
    check(browser.run("return window.ncpView.state().playing;"), "space plays")
    browser.press("space")
    check(not browser.run("return window.ncpView.state().playing;"), "space pauses")


def check_importance_toggle(browser, names):
    fill = "return document.querySelector('#wiring .neuron[data-neuron=\"%s\"] circle')" \
           ".getAttribute('fill');" % names[-1]
    before = browser.run(fill)
    browser.click("#importance")
    check(browser.run("return window.ncpView.state().importance;"), "the importance toggle")
    check(browser.run(fill) != before, "importance recolours the neurons")
    browser.click("#importance")


def test_pendulum(browser, binary, source, out):
    """Every control of the page, on the TW circuit trained for the roboschool pendulum."""
    page, names, rows, circuit, synapses = pendulum_page(binary, source, out)
    check_loading(browser, page, rows)
    check_seeking(browser, names, rows)
    check_neuron_panel(browser, circuit, synapses)
    check_playback(browser, rows)
    check_importance_toggle(browser, names)

    browser.run("window.ncpView.seek(arguments[0]);", len(rows) // 3)
    png = browser.screenshot()
    (out / "invpend.png").write_bytes(png)
    colours = webdriver.distinct_colours(png, sample=3)
    check(colours > 50, "the screenshot is not blank (%d colours)" % colours)
    check(page_errors(browser) == [], "no console error after using every control")


def test_scene(browser, binary, out, task, circuit, name, *extra, scale="(beyond: saturated)"):
    """One page per scene: ready, no console error, the episode drawn, the colour scale's
    legend as expected (-90 to 0 mV, or the episode's own range where it goes far beyond)."""
    page = out / (name + ".html")
    ncp(binary, "view", task, "--circuit", circuit, "--seed", "2", "--out", str(page), *extra)
    ready, stats, _ = load(browser, page)
    check(ready, name + ": data-ready")
    steps = browser.run("return window.ncpView.state().steps;")
    browser.run("window.ncpView.seek(arguments[0]);", steps // 2)
    (out / (name + ".png")).write_bytes(browser.screenshot())
    scene = browser.screenshot("#scene")
    colours = webdriver.distinct_colours(scene)
    check(colours > 10, "%s: the scene is drawn (%d colours)" % (name, colours))
    legend = browser.run("return document.getElementById('colour-scale').textContent;")
    check(scale in legend, "%s: colour scale says %r: %r" % (name, scale, legend))
    check(page_errors(browser) == [], name + ": no console error")
    print("%s: %d steps, ready after %.0f ms" % (name, steps, stats["loadMs"]))


def test_network(browser, binary, out):
    """A network policy's page (an lstm: hidden units and cells): ready, no console error, the
    units' values those of the trace at every step looked at, no wiring panel."""
    run = out / "lstm-run"
    shutil.rmtree(run, ignore_errors=True)  # --out-dir outlives a test run
    ncp(binary, "train", "parking", "--policy", "lstm:3", "--agents", "1", "--iterations", "2",
        "--seed", "3", "--out", str(run))
    network = str(run / "best.json")
    trace = out / "lstm.csv"
    ncp(binary, "trace", "parking", "--circuit", network, "--out", str(trace))
    names, rows = read_trace(trace)
    check(names == ["unit0", "unit1", "unit2", "cell0", "cell1", "cell2"],
          "the lstm's trace columns: %s" % names)
    page = out / "lstm.html"
    ncp(binary, "view", "parking", "--circuit", network, "--trace", str(trace), "--out", str(page))
    ready, stats, _ = load(browser, page)
    check(ready, "network: data-ready")
    check_seeking(browser, names, rows)
    hidden = browser.run("return [getComputedStyle(document.getElementById('wiring-panel')).display,"
                         " getComputedStyle(document.getElementById('neuron-panel')).display];")
    check(hidden == ["none", "none"], "network: no wiring or neuron panel (%s)" % hidden)
    subtitle = browser.run("return document.getElementById('subtitle').textContent;")
    check("network lstm:3" in subtitle, "network: the subtitle names it: %r" % subtitle)
    browser.run("window.ncpView.select('unit1'); window.ncpView.play();")
    time.sleep(0.5)
    browser.run("window.ncpView.pause();")
    png = browser.screenshot()
    (out / "lstm.png").write_bytes(png)
    check(webdriver.distinct_colours(png, sample=3) > 20, "network: the page is drawn")
    check(page_errors(browser) == [], "network: no console error")
    print("network: %d steps, ready after %.0f ms" % (len(rows), stats["loadMs"]))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--ncp", required=True, help="the ncp binary")
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--out-dir", default="")
    args = parser.parse_args()
    tools = webdriver.chromium_tools()
    if tools is None:
        print("SKIPPED: chromium and chromium-driver are not installed "
              "(scripts/install-deps.sh installs them)")
        return SKIP
    out = pathlib.Path(args.out_dir or tempfile.mkdtemp(prefix="ncp-view-"))
    out.mkdir(parents=True, exist_ok=True)
    source = pathlib.Path(args.source_dir)
    browser = webdriver.Browser(*tools)
    try:
        test_pendulum(browser, args.ncp, source, out)
        test_scene(browser, args.ncp, out, "mountaincar-gym", "trained", "mountaincar-gym")
        test_scene(browser, args.ncp, out, "parking", "trained", "parking")
        test_scene(browser, args.ncp, out, "cartpole-rllab", "trained", "cartpole-rllab")
        test_scene(browser, args.ncp, out, "mountaincar-rllab", "trained", "mountaincar-rllab")
        # The cheetah's projected inputs are unbounded: its potentials leave -90..0 mV far
        # behind, and the scale is the episode's own.
        test_scene(browser, args.ncp, out, "halfcheetah", "trained", "halfcheetah",
                   scale="this episode's range")
        test_network(browser, args.ncp, out)
    finally:
        browser.close()
    print("screenshots and pages in %s" % out)
    print("viewer checks: %d of %d failed" % (checks["failed"], checks["passed"] + checks["failed"]))
    return 1 if checks["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
