// The episode viewer's circuit (docs/viewer.md; loaded after scene.js and before viewer.js, in
// the same script): the wiring drawn once, the legend, and per step only the colours of its
// neurons and synapses, from the potentials and currents the C++ side computed.
function ncpBuildWiring(parts, data, tools) {
  'use strict';
  const { el, finite, fixed, onNeuronClick, onBackgroundClick } = tools;
  const svg = parts.svg;
  const neurons = data.neurons;
  const synapses = data.synapses;
  const clamp01 = (v) => Math.min(1, Math.max(0, v));

  // Colours: potentials on a viridis-like scale over the episode's range, importance
  // from light grey to dark red, synapses in their polarity's colour (as the wiring figure).
  const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const HEAT = [[240, 240, 240], [253, 187, 132], [227, 74, 51], [127, 0, 0]];
  function ramp(stops, t) {
    if (!finite(t)) return 'rgb(255,255,255)';
    const x = clamp01(t) * (stops.length - 1);
    const i = Math.min(stops.length - 2, Math.floor(x));
    const f = x - i;
    const c = stops[i].map((a, k) => Math.round(a + (stops[i + 1][k] - a) * f));
    return 'rgb(' + c.join(',') + ')';
  }
  const rampCss = (stops) =>
    'linear-gradient(to right,' + stops.map((_, i) => ramp(stops, i / (stops.length - 1))).join(',') + ')';

  // One scale for every page, the inhibitory to the excitatory reversal potential, where a
  // neuron's potential stays unless an input drives it beyond; an episode that goes far beyond
  // it (unbounded inputs such as the cheetah's projected ones) gets its own range instead, so
  // that its colours do not all saturate.
  let lowest = -90, highest = 0;
  let episodeLow = Infinity, episodeHigh = -Infinity;
  for (const row of data.potentials)
    for (const v of row) if (finite(v)) { episodeLow = Math.min(episodeLow, v); episodeHigh = Math.max(episodeHigh, v); }
  const widened = episodeHigh - episodeLow > 2 * (highest - lowest);
  if (widened) { lowest = Math.floor(episodeLow); highest = Math.ceil(episodeHigh); }
  let largestCurrent = 0;
  for (const row of data.currents)
    for (const v of row) if (finite(v)) largestCurrent = Math.max(largestCurrent, Math.abs(v));
  const potentialShade = (v) => ramp(VIRIDIS, (v - lowest) / (highest - lowest));
  const potentialText = (v) => (finite(v) && (v - lowest) / (highest - lowest) > 0.6 ? '#000' : '#fff');
  const synapseColour = (s) => data.colours[s.kind];

  // The layout of `ncp plot wiring`, scaled to 100 units per layout unit.
  const RADIUS = 20;
  const at = (n) => [100 * n.x, 100 * (3 - n.y)];
  const shapes = { circles: [], labels: [], groups: [], synapseParts: [] };

  function arrowHead(kind, x, y, dx, dy, parent) {
    if (kind === 'excitatory') {
      const px = -dy, py = dx;
      return el('polygon', { points: [x, y, x - 9 * dx + 4.5 * px, y - 9 * dy + 4.5 * py,
        x - 9 * dx - 4.5 * px, y - 9 * dy - 4.5 * py].join(' ') }, parent);
    }
    if (kind === 'inhibitory') return el('circle', { cx: x - 3.5 * dx, cy: y - 3.5 * dy, r: 3.5 }, parent);
    return null;
  }

  function buildSynapse(s, index, parent, largestWeight) {
    const g = el('g', { class: 'synapse ' + s.kind, 'data-synapse': index }, parent);
    const [ax, ay] = at(neurons[s.source]);
    const [bx, by] = at(neurons[s.target]);
    const width = 0.8 + 3.2 * s.weight / largestWeight;
    let stroke;
    if (s.source === s.target) {
      stroke = el('path', { class: 'loop', d: 'M ' + (ax - 8) + ' ' + (ay - RADIUS + 2) + ' C ' + (ax - 30) + ' ' +
        (ay - 60) + ' ' + (ax + 30) + ' ' + (ay - 60) + ' ' + (ax + 8) + ' ' + (ay - RADIUS + 2) }, g);
      g.head = null;
    } else {
      const length = Math.hypot(bx - ax, by - ay);
      const dx = (bx - ax) / length, dy = (by - ay) / length;
      // A chemical synapse back the other way: the two drawn side by side (as the figure).
      const back = synapses.some((r) => r.source === s.target && r.target === s.source &&
        (r.kind === 'gap_junction') === (s.kind === 'gap_junction'));
      const shift = back && s.kind !== 'gap_junction' ? 5 : 0;
      const ox = -dy * shift, oy = dx * shift;
      const ex = bx - dx * RADIUS + ox, ey = by - dy * RADIUS + oy;
      stroke = el('line', { x1: ax + dx * RADIUS + ox, y1: ay + dy * RADIUS + oy, x2: ex, y2: ey }, g);
      g.head = arrowHead(s.kind, ex, ey, dx, dy, g);
    }
    stroke.setAttribute('stroke-width', width);
    if (s.kind === 'gap_junction') stroke.setAttribute('stroke-dasharray', '6 4');
    const title = el('title', {}, g);
    title.textContent = neurons[s.source].name + ' \u2192 ' + neurons[s.target].name + ' (' +
      s.kind.replace('_', ' ') + ', w ' + fixed(s.weight, 3) + ')';
    shapes.synapseParts.push({ group: g, stroke: stroke, head: g.head });
  }

  function build() {
    const roles = ['sensory', 'inter', 'command', 'motor'];
    roles.forEach((role, layer) => {
      const label = el('text', { class: 'role-label', x: -88, y: 100 * layer, fill: data.colours.roles[layer] }, svg);
      label.textContent = role;
    });
    const edges = el('g', {}, svg);
    const largestWeight = synapses.reduce((a, s) => Math.max(a, s.weight), 1e-9);
    synapses.forEach((s, i) => buildSynapse(s, i, edges, largestWeight));
    neurons.forEach((n, i) => {
      const [x, y] = at(n);
      const g = el('g', { class: 'neuron', 'data-neuron': n.name, transform: 'translate(' + x + ',' + y + ')' }, svg);
      const circle = el('circle', { r: RADIUS, stroke: data.colours.roles[roles.indexOf(n.role)] }, g);
      const label = el('text', {}, g);
      label.textContent = n.name;
      const title = el('title', {}, g);
      title.textContent = n.name + ' (' + n.role + ')';
      g.addEventListener('click', (e) => { e.stopPropagation(); onNeuronClick(i); });
      shapes.circles.push(circle);
      shapes.labels.push(label);
      shapes.groups.push(g);
    });
    svg.addEventListener('click', onBackgroundClick);
  }

  function draw(t, importanceOn) {
    const importance = importanceOn && data.importance;
    neurons.forEach((n, i) => {
      let fill, text;
      if (importance) {
        const e = data.importance.neurons[i];
        fill = e ? ramp(HEAT, e.importance) : '#fff';
        text = e && e.importance > 0.55 ? '#fff' : '#000';
      } else {
        const v = data.potentials[t][i];
        fill = potentialShade(v);
        text = potentialText(v);
      }
      shapes.circles[i].setAttribute('fill', fill);
      shapes.labels[i].setAttribute('fill', text);
    });
    synapses.forEach((s, i) => {
      const part = shapes.synapseParts[i];
      let colour, opacity;
      if (importance) {
        const e = data.importance.synapses[i];
        colour = e ? ramp(HEAT, 0.15 + 0.85 * e.importance) : '#ccc';
        opacity = e ? 1 : 0.5;
      } else {
        const current = data.currents[t][i];
        colour = synapseColour(s);
        opacity = finite(current) && largestCurrent > 0
          ? 0.12 + 0.88 * Math.sqrt(Math.abs(current) / largestCurrent) : 0.12;
      }
      part.stroke.setAttribute('stroke', colour);
      part.stroke.setAttribute('stroke-opacity', opacity);
      if (part.head) {
        part.head.setAttribute('fill', colour);
        part.head.setAttribute('fill-opacity', opacity);
      }
    });
  }

  function drawLegend(importanceOn) {
    const c = data.colours;
    const swatch = (colour, dashed) => '<span class="swatch" style="background:' +
      (dashed ? 'repeating-linear-gradient(to right,' + colour + ' 0 6px,transparent 6px 10px)' : colour) + '"></span>';
    parts.legend.innerHTML = swatch(c.excitatory) + 'excitatory &#9654;' + swatch(c.inhibitory) +
      'inhibitory &#9679;' + swatch(c.gap_junction, true) + 'gap junction';
    const scale = parts.scale;
    if (importanceOn && data.importance) {
      const a = data.importance;
      scale.innerHTML = 'importance |&Delta; return| / max (neurons and synapses each)<span class="bar" style="background:' +
        rampCss(HEAT) + '"></span>0 &hellip; 1; ' + 'baseline ' + fixed(a.baseline.mean, 3) + ' &plusmn; ' +
        fixed(a.baseline.std, 3) + ' over ' + a.episodes + ' episodes; white: not analysed';
    } else {
      scale.innerHTML = 'neuron: potential now <span class="bar" style="background:' + rampCss(VIRIDIS) +
        '"></span>' + lowest + ' &hellip; ' + highest + ' mV' +
        (widened ? ' (this episode\'s range: it goes far beyond -90 &hellip; 0)' : ' (beyond: saturated)') +
        '; synapse: opacity = ' +
        '|current| now (largest ' + fixed(largestCurrent, 2) + ')';
    }
  }

  // The selected neuron (-1: none), its synapses and the neurons they link stand out; the
  // page fades the rest (.focus in viewer.css).
  function highlight(i) {
    svg.classList.toggle('focus', i >= 0);
    const linked = new Set([i]);
    synapses.forEach((s, k) => {
      const on = i >= 0 && (s.source === i || s.target === i);
      shapes.synapseParts[k].group.classList.toggle('highlight', on);
      if (on) { linked.add(s.source); linked.add(s.target); }
    });
    shapes.groups.forEach((g, k) => {
      g.classList.toggle('selected', k === i);
      g.classList.toggle('highlight', i >= 0 && linked.has(k));
    });
  }

  build();
  return { draw: draw, drawLegend: drawLegend, highlight: highlight };
}
