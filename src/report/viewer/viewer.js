// The episode viewer (docs/viewer.md): one recorded episode of a circuit policy (or of a
// network policy: no wiring, its hidden units in place of the potentials), written into
// the page by `ncp view` as the JSON in #ncp-data. Everything is drawn once at load; playing
// only sets attributes and text, from values the C++ side computed (scene coordinates,
// synapse currents, conductances), so a long episode plays at the display's frame rate.
(function () {
  'use strict';
  const loadStart = performance.now();
  const data = JSON.parse(document.getElementById('ncp-data').textContent);
  const SVG_NS = document.getElementById('wiring').namespaceURI;
  const steps = data.steps.length;
  const neurons = data.neurons;
  const synapses = data.synapses;
  const isNetwork = data.policy.kind === 'network';
  const $ = (id) => document.getElementById(id);

  const view = { step: 0, playing: false, speed: 1, selected: -1, importance: false };
  const stats = { frames: 0, renders: 0, slowestRenderMs: 0, renderMsTotal: 0, loadMs: 0 };

  function el(tag, attrs, parent) {
    const node = document.createElementNS(SVG_NS, tag);
    for (const key in attrs) node.setAttribute(key, attrs[key]);
    if (parent) parent.appendChild(node);
    return node;
  }
  function html(tag, className, parent, text) {
    const node = document.createElement(tag);
    if (className) node.className = className;
    if (text !== undefined) node.textContent = text;
    if (parent) parent.appendChild(node);
    return node;
  }
  const finite = (v) => typeof v === 'number' && isFinite(v);
  const fixed = (v, digits) => (finite(v) ? v.toFixed(digits) : '\u2014');
  const signed = (v, digits) => (finite(v) && v >= 0 ? '+' : '') + fixed(v, digits);

  function cumulative(values) {
    let sum = 0;
    return values.map((v) => (sum += v));
  }
  const returns = cumulative(data.rewards);
  const trainingReturns = cumulative(data.training_rewards);

  // ---- The scene (scene.js): static shapes once, per step the coordinates C++ computed.
  function buildScene() {
    return ncpBuildScene($('scene'), data, { el: el, finite: finite, fixed: fixed, signed: signed });
  }

  // ---- The circuit (wiring.js): drawn once, recoloured per step.
  let wiring = null;

  function buildWiring() {
    if (isNetwork) {
      // Nothing to draw or to click: the panels of the wiring and of one neuron go.
      $('wiring-panel').style.display = 'none';
      $('neuron-panel').style.display = 'none';
      $('traces-panel').querySelector('h2').textContent = 'Hidden units (activations)';
      return { draw() {}, drawLegend() {}, highlight() {} };
    }
    return ncpBuildWiring({ svg: $('wiring'), legend: $('wiring-legend'), scale: $('colour-scale') }, data, {
      el: el, finite: finite, fixed: fixed,
      onNeuronClick: (i) => select(view.selected === i ? -1 : i),
      onBackgroundClick: () => select(-1),
    });
  }
  const drawWiring = (t) => wiring.draw(t, view.importance);
  const drawLegend = () => wiring.drawLegend(view.importance);

  // ---- Potential traces: each neuron's whole episode drawn once, one cursor over them all.
  const traces = { values: [], rows: [], canvases: [] };
  const TRACE_PAD = 32;  // px at the left of each trace for its range's labels
  const traceX = (t, width) =>
    TRACE_PAD + (steps > 1 ? t / (steps - 1) : 0.5) * (width - TRACE_PAD - 1);

  function buildTraces() {
    const box = $('traces');
    neurons.forEach((n, i) => {
      const row = html('div', 'row', box);
      row.dataset.neuron = n.name;
      html('span', 'name', row, n.name).title = n.name + ' (' + (n.label || n.role) + ')';
      traces.canvases.push(html('canvas', '', row));
      const value = html('span', 'potential', row);
      value.dataset.neuronValue = n.name;
      traces.values.push(value);
      traces.rows.push(row);
      row.addEventListener('click', () => select(view.selected === i ? -1 : i));
    });
    drawTraceLines();
  }

  function drawTraceLines() {
    const ratio = window.devicePixelRatio || 1;
    traces.canvases.forEach((canvas, i) => {
      const width = Math.max(50, canvas.clientWidth), height = Math.max(10, canvas.clientHeight);
      canvas.width = Math.round(width * ratio);
      canvas.height = Math.round(height * ratio);
      const g = canvas.getContext('2d');
      g.scale(ratio, ratio);
      let lo = Infinity, hi = -Infinity;
      for (let t = 0; t < steps; ++t) {
        const v = data.potentials[t][i];
        if (finite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      }
      if (!(hi > lo)) { lo -= 1; hi += 1; }
      g.fillStyle = '#f7f7f7';
      g.fillRect(0, 0, width, height);
      g.strokeStyle = data.colours.roles[['sensory', 'inter', 'command', 'motor'].indexOf(neurons[i].role)];
      g.lineWidth = 1.2;
      g.beginPath();
      let drawing = false;
      for (let t = 0; t < steps; ++t) {
        const v = data.potentials[t][i];
        if (!finite(v)) { drawing = false; continue; }
        const x = traceX(t, width);
        const y = height - 2 - ((v - lo) / (hi - lo)) * (height - 4);
        if (drawing) g.lineTo(x, y); else g.moveTo(x, y);
        drawing = true;
      }
      g.stroke();
      g.fillStyle = '#888';
      g.font = '9px sans-serif';
      const digits = isNetwork ? 2 : 1;  // activations within [-1, 1]; potentials in mV
      g.fillText(fixed(hi, digits), 2, 9);
      g.fillText(fixed(lo, digits), 2, height - 2);
    });
    measureCursor();
    placeCursor(view.step);
  }

  // Where the traces are, measured once per resize: reading layout while playing would force
  // the browser to lay out the page every frame.
  const cursor = { left: 0, width: 0, element: null };

  function measureCursor() {
    const canvas = traces.canvases[0];
    cursor.element = $('cursor');
    cursor.left = canvas ? canvas.offsetLeft : 0;
    cursor.width = canvas ? canvas.clientWidth : 0;
  }

  function placeCursor(t) {
    if (!cursor.element) return;
    const x = cursor.left + traceX(t, cursor.width);
    cursor.element.style.transform = 'translateX(' + (x - 1) + 'px)';
  }

  // ---- Observations, actions and the reward so far, each with its place in the episode's range.
  const io = [];

  function buildIo() {
    const body = $('io').tBodies[0];
    const group = (title) => { html('td', '', html('tr', 'group', body), title).colSpan = 3; };
    const add = (label, series, digits) => {
      const row = html('tr', '', body);
      html('td', '', row, label);
      const value = html('span', '', html('td', 'value', row));
      const track = html('div', 'track', html('td', 'meter', row));
      const fill = html('div', 'fill', track);
      let lo = 0, hi = 0;
      for (const v of series) if (finite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      io.push({ series: series, digits: digits, value: value, fill: fill, lo: lo, hi: hi });
    };
    const column = (rows, k) => rows.map((r) => r[k]);
    group('observations');
    data.observation_labels.forEach((label, k) => add(label, column(data.observations, k), 4));
    group('actions');
    data.action_labels.forEach((label, k) => add(label, column(data.actions, k), 4));
    group('reward');
    add('reward this step', data.rewards, 4);
    add('return so far', returns, 3);
    add('training return so far', trainingReturns, 3);
  }

  function drawIo(t) {
    for (const item of io) {
      const v = item.series[t];
      item.value.textContent = fixed(v, item.digits);
      // A bar from zero to the value, on the range of the episode's values (zero included).
      const span = item.hi - item.lo || 1;
      const zero = (0 - item.lo) / span, at = finite(v) ? (v - item.lo) / span : zero;
      item.fill.style.left = 100 * Math.min(zero, at) + '%';
      item.fill.style.width = 100 * Math.abs(at - zero) + '%';
    }
  }

  // ---- The selected neuron: its parameters, its time constant now, its synapses highlighted.
  const details = { cells: {}, synapseCurrents: [] };

  function select(i) {
    view.selected = i;
    const name = i >= 0 ? neurons[i].name : '';
    $('neuron-panel').dataset.neuron = name;
    wiring.highlight(i);
    traces.rows.forEach((r, k) => r.classList.toggle('selected', k === i));
    buildDetails(i);
    drawDetails(view.step);
  }

  function buildDetails(i) {
    const box = $('neuron-details');
    box.textContent = '';
    details.cells = {};
    details.synapseCurrents = [];
    if (isNetwork) return;
    if (i < 0) {
      html('p', 'hint', box, 'Click a neuron in the circuit or a row below.');
      return;
    }
    const n = neurons[i];
    html('h3', 'neuron-name', box, n.name + ' (' + n.role + ')');
    const table = html('table', '', box);
    const row = (label, key, text) => {
      const tr = html('tr', '', table);
      html('td', '', tr, label);
      details.cells[key] = html('td', 'value', tr, text || '');
      details.cells[key].dataset.field = key;
    };
    row('C_m', 'cm', String(n.cm));
    row('G_leak', 'gleak', String(n.gleak));
    row('V_leak [mV]', 'vleak', String(n.vleak));
    if (n.held !== null) row('held at [mV]', 'held', String(n.held));
    row('\u03c4 at rest = C_m / G_leak [s]', 'tau_rest', fixed(n.cm / n.gleak, 4));
    row('potential now [mV]', 'potential');
    row('total conductance now', 'conductance');
    row('\u03c4 now = C_m / total conductance [s]', 'tau');
    const e = data.importance && data.importance.neurons[i];
    if (e) row('silenced: return (\u0394 baseline)', 'importance',
      fixed(e.mean, 3) + ' \u00b1 ' + fixed(e.std, 3) + ' (' + signed(e.change, 3) + ')');
    const list = html('div', 'synapses', box);
    synapses.forEach((s, k) => {
      if (s.source !== i && s.target !== i) return;
      const line = html('div', '', list);
      const other = s.source === i ? neurons[s.target].name : neurons[s.source].name;
      line.appendChild(document.createTextNode((s.source === i ? 'to ' : 'from ') + other + ': ' +
        s.kind.replace('_', ' ') + ', w ' + fixed(s.weight, 3) + (s.sigma !== null ? ', \u03c3 ' +
        fixed(s.sigma, 3) : '') + ', current now '));
      details.synapseCurrents.push({ cell: html('span', 'mono', line), index: k });
    });
  }

  function drawDetails(t) {
    const i = view.selected;
    if (i < 0 || isNetwork) return;
    const g = data.conductances[t][i];
    details.cells.potential.textContent = fixed(data.potentials[t][i], 3);
    details.cells.conductance.textContent = fixed(g, 4);
    details.cells.tau.textContent = finite(g) && g > 0 ? fixed(neurons[i].cm / g, 4) : '\u2014';
    for (const s of details.synapseCurrents) s.cell.textContent = fixed(data.currents[t][s.index], 3);
  }

  // ---- One step on the page, and playback at the scene's real-time pace times the speed.
  let drawScene = () => '';
  const secondsPerStep = data.scene.seconds_per_step || 0.02;

  function show(t) {
    const begin = performance.now();
    view.step = t;
    $('scene-caption').textContent = 'step ' + data.steps[t] + '  ' + drawScene(t) + '  action ' +
      data.actions[t].map((a) => signed(a, 2)).join(' ') + '  return so far ' + fixed(returns[t], 2);
    drawWiring(t);
    drawIo(t);
    drawDetails(t);
    traces.values.forEach((cell, i) => { cell.textContent = fixed(data.potentials[t][i], 3); });
    placeCursor(t);
    $('scrubber').value = t;
    $('step-label').textContent = 'step ' + data.steps[t] + ' (' + (t + 1) + ' of ' + steps + ')';
    const ms = performance.now() - begin;
    stats.renders += 1;
    stats.renderMsTotal += ms;
    stats.slowestRenderMs = Math.max(stats.slowestRenderMs, ms);
  }

  // `run` numbers each play(): a frame requested by an earlier one (paused and played again
  // before it came) must not run a second loop beside the new one.
  let position = 0, lastTime = null, playStart = 0, playFrames = 0, run = 0;

  function tick(now, of) {
    if (!view.playing || of !== run) return;
    stats.frames += 1;
    playFrames += 1;
    if (lastTime !== null) position += (Math.min(0.25, (now - lastTime) / 1000) * view.speed) / secondsPerStep;
    lastTime = now;
    const t = Math.min(steps - 1, Math.floor(position));
    if (t !== view.step) show(t);
    if (t >= steps - 1) { pause(); return; }
    requestAnimationFrame((time) => tick(time, of));
  }

  function play() {
    if (view.playing) return;
    if (view.step >= steps - 1) seek(0);
    view.playing = true;
    position = view.step;
    lastTime = null;
    playStart = performance.now();
    playFrames = 0;
    $('play').innerHTML = '&#10074;&#10074; pause';
    const of = ++run;
    requestAnimationFrame((time) => tick(time, of));
  }

  function pause() {
    view.playing = false;
    $('play').innerHTML = '&#9654; play';
  }

  function seek(t) {
    const step = Math.max(0, Math.min(steps - 1, Math.round(Number(t)) || 0));
    position = step;
    show(step);
  }

  function setImportance(on) {
    view.importance = !!(on && data.importance);
    $('importance').checked = view.importance;
    drawLegend();
    drawWiring(view.step);
  }

  function bindControls() {
    $('play').addEventListener('click', () => (view.playing ? pause() : play()));
    $('back').addEventListener('click', () => { pause(); seek(view.step - 1); });
    $('forward').addEventListener('click', () => { pause(); seek(view.step + 1); });
    const scrubber = $('scrubber');
    scrubber.max = steps - 1;
    scrubber.addEventListener('input', () => { pause(); seek(scrubber.value); });
    $('speed').addEventListener('change', (e) => { view.speed = Number(e.target.value) || 1; });
    $('importance').addEventListener('change', (e) => setImportance(e.target.checked));
    $('importance-toggle').hidden = !data.importance;
    document.addEventListener('keydown', (e) => {
      if (e.target && e.target.tagName === 'SELECT') return;
      const jump = e.shiftKey ? 10 : 1;
      const actions = {
        ' ': () => (view.playing ? pause() : play()),
        ArrowRight: () => { pause(); seek(view.step + jump); },
        ArrowLeft: () => { pause(); seek(view.step - jump); },
        Home: () => { pause(); seek(0); },
        End: () => { pause(); seek(steps - 1); },
      };
      if (!actions[e.key]) return;
      e.preventDefault();
      actions[e.key]();
    });
    let pending = false;
    window.addEventListener('resize', () => {
      if (pending) return;
      pending = true;
      requestAnimationFrame(() => { pending = false; drawTraceLines(); });
    });
  }

  function header() {
    $('title').textContent = data.title;
    const a = data.importance;
    $('subtitle').textContent = data.task.name + ' (' + data.task.environment + '), ' + steps + ' steps, return ' +
      fixed(returns[steps - 1], 3) + ' (training ' + fixed(trainingReturns[steps - 1], 3) + '); ' +
      (isNetwork ? 'network ' + data.policy.description : 'gap junctions ' + data.gap_junctions.replace('_', ' ')) +
      (a ? '; importance from ' + a.episodes + ' episodes of ' + a.task : '');
  }

  // What a test (or a console) reads and drives (docs/viewer.md).
  window.ncpView = {
    state() {
      const potentials = {};
      neurons.forEach((n, i) => { potentials[n.name] = data.potentials[view.step][i]; });
      return { step: view.step, steps: steps, traceStep: data.steps[view.step], potentials: potentials,
        playing: view.playing, selected: view.selected >= 0 ? neurons[view.selected].name : null,
        importance: view.importance };
    },
    seek: seek,
    play: play,
    pause: pause,
    select(name) { select(neurons.findIndex((n) => n.name === name)); },
    setImportance: setImportance,
    stats() {
      const seconds = (performance.now() - playStart) / 1000;
      return Object.assign({}, stats, { meanRenderMs: stats.renders ? stats.renderMsTotal / stats.renders : 0,
        fps: view.playing && seconds > 0 ? playFrames / seconds : null });
    },
  };

  try {
    header();
    drawScene = buildScene();
    wiring = buildWiring();
    buildIo();
    buildTraces();
    bindControls();
    drawLegend();
    seek(0);
    stats.loadMs = performance.now();
    stats.scriptMs = performance.now() - loadStart;
    document.body.dataset.ready = '1';
  } catch (error) {
    const banner = html('p', 'error', document.body, 'The viewer failed: ' + error);
    document.body.insertBefore(banner, document.body.firstChild);
    throw error;
  }
})();
