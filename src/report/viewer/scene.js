// The episode viewer's scene (docs/viewer.md; loaded before viewer.js, in the same script):
// what `ncp plot episode` draws (src/report/animation.cpp), as SVG. Shapes are made once;
// the function each scene returns moves them to step t, from coordinates the C++ side
// computed (src/report/viewer_scene.cpp), and returns the caption of that step.
function ncpBuildScene(svg, data, tools) {
  'use strict';
  const { el, finite, fixed, signed } = tools;
  const scene = data.scene;
  const [x0, x1, y0, y1] = scene.view || [0, 1, 0, 1];
  const height = y1 - y0;
  svg.setAttribute('viewBox', [x0, -y1, x1 - x0, height].join(' '));
  const world = el('g', { transform: 'scale(1,-1)' }, svg);  // world coordinates, y up
  // Line widths in pixels whatever the scale of the world.
  const line = (attrs) => el('line', Object.assign({ 'vector-effect': 'non-scaling-stroke' }, attrs), world);
  const polyline = (points, attrs) => el('polyline', Object.assign({ points: points.map((p) => p.join(',')).join(' '),
    fill: 'none' }, attrs), world);

  function cartPole() {
    const hw = scene.half_width;
    line({ x1: x0, y1: 0, x2: x1, y2: 0, stroke: '#999', 'stroke-width': 2 });
    for (const r of [-scene.rail, scene.rail])
      line({ x1: r, y1: -0.1 * height, x2: r, y2: 0.1 * height, stroke: '#999', 'stroke-width': 2 });
    const cart = el('rect', { y: -hw / 2, width: 2 * hw, height: hw, fill: '#1f77b4', 'fill-opacity': 0.85 }, world);
    const pole = line({ y1: 0, stroke: '#d62728', 'stroke-width': 6, 'stroke-linecap': 'round' });
    const axle = el('circle', { cy: 0, r: hw / 6, fill: '#000' }, world);
    return (t) => {
      const x = scene.x[t];
      cart.setAttribute('x', x - hw);
      pole.setAttribute('x1', x);
      pole.setAttribute('x2', scene.tip_x[t]);
      pole.setAttribute('y2', scene.tip_y[t]);
      axle.setAttribute('cx', x);
      return 'x ' + signed(x, 2) + '  theta ' + signed(scene.theta[t], 3);
    };
  }

  function car() {
    polyline(scene.track, { stroke: '#000', 'stroke-width': 2, 'vector-effect': 'non-scaling-stroke' });
    const [gx, gy] = scene.goal;
    line({ x1: gx, y1: gy, x2: gx, y2: gy + 0.11 * height, stroke: '#2ca02c', 'stroke-width': 3 });
    el('polygon', { points: [gx, gy + 0.11 * height, gx + 0.04 * height, gy + 0.095 * height, gx,
      gy + 0.08 * height].join(' '), fill: '#2ca02c' }, world);
    const body = el('circle', { r: scene.radius, fill: '#1f77b4' }, world);
    return (t) => {
      body.setAttribute('cx', scene.x[t]);
      body.setAttribute('cy', scene.y[t]);
      return 'x ' + signed(scene.x[t], 3) + '  v ' + signed(scene.v[t], 4);
    };
  }

  function rover() {
    const size = Math.max(x1 - x0, height);
    const grid = Math.pow(10, Math.floor(Math.log10(size / 5)));  // 5 to 50 lines
    for (let gx = Math.ceil(x0 / grid) * grid; gx <= x1; gx += grid)
      line({ x1: gx, y1: y0, x2: gx, y2: y1, stroke: '#eee', 'stroke-width': 1 });
    for (let gy = Math.ceil(y0 / grid) * grid; gy <= y1; gy += grid)
      line({ x1: x0, y1: gy, x2: x1, y2: gy, stroke: '#eee', 'stroke-width': 1 });
    const r = 0.015 * size;
    polyline(scene.landmarks, { stroke: '#7f7f7f', 'stroke-width': 1.5, 'vector-effect': 'non-scaling-stroke' });
    for (const [lx, ly] of scene.landmarks) el('circle', { cx: lx, cy: ly, r: r * 0.6, fill: '#7f7f7f' }, world);
    polyline(scene.path, { stroke: '#1f77b4', 'stroke-opacity': 0.15, 'stroke-width': 2,
      'vector-effect': 'non-scaling-stroke' });
    // The path so far: the whole path, dashed as long as the distance travelled by then (a
    // dash is measured in world units, so is this line's width).
    const travelled = polyline(scene.path, { stroke: '#1f77b4', 'stroke-width': 0.3 * r,
      'stroke-linejoin': 'round' });
    const body = el('circle', { r: r, fill: '#d62728' }, world);
    const heading = line({ stroke: '#d62728', 'stroke-width': 2.5 });
    return (t) => {
      const [x, y] = scene.path[t];
      const theta = scene.theta[t];
      travelled.setAttribute('stroke-dasharray', Math.max(1e-9, scene.travelled[t]) + ' 1e9');
      body.setAttribute('cx', x);
      body.setAttribute('cy', y);
      heading.setAttribute('x1', x);
      heading.setAttribute('y1', y);
      heading.setAttribute('x2', x + 4 * r * Math.cos(theta));
      heading.setAttribute('y2', y + 4 * r * Math.sin(theta));
      return 't ' + fixed(scene.seconds_per_step * data.steps[t], 1) + ' s  x ' + signed(x, 3) +
        '  y ' + signed(y, 3) + '  heading ' + signed(theta, 2);
    };
  }

  // The camera follows the torso: the view box moves, the ground's metre marks show the speed.
  function cheetah() {
    const xs = scene.camera.filter(finite);
    const lo = xs.reduce((a, b) => Math.min(a, b), 0) - 3, hi = xs.reduce((a, b) => Math.max(a, b), 0) + 3;
    line({ x1: lo, y1: 0, x2: hi, y2: 0, stroke: '#999', 'stroke-width': 2 });
    for (let m = Math.ceil(lo * 2) / 2; m <= hi; m += 0.5)
      line({ x1: m, y1: 0, x2: m, y2: -0.08, stroke: '#999', 'stroke-width': 1 });
    const parts = scene.colours.map((c) => line({ stroke: c, 'stroke-width': 7, 'stroke-linecap': 'round' }));
    return (t) => {
      const s = scene.segments[t];
      parts.forEach((p, i) => {
        p.setAttribute('x1', s[4 * i]);
        p.setAttribute('y1', s[4 * i + 1]);
        p.setAttribute('x2', s[4 * i + 2]);
        p.setAttribute('y2', s[4 * i + 3]);
      });
      svg.setAttribute('viewBox', [scene.camera[t] - 2, -y1, 4, height].join(' '));
      return 'x ' + signed(scene.camera[t], 2) + ' m  v ' + signed(scene.v[t], 2) + ' m/s';
    };
  }

  function none() {
    svg.setAttribute('viewBox', '0 0 100 30');
    const text = el('text', { x: 50, y: 15, 'text-anchor': 'middle', 'font-size': 4, fill: '#777' }, svg);
    text.textContent = 'no drawing for the environment ' + data.task.environment;
    return () => '';
  }

  const scenes = { cart_pole: cartPole, car: car, rover: rover, cheetah: cheetah };
  return (scenes[scene.kind] || none)();
}
