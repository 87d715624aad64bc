// The error curve under the viewer (docs/cli.md §Pages): every error series against the frame
// number, drawn by uPlot, with a line at the frame being shown; a click or drag on it seeks.
import uPlot from 'uplot';

const PLOT_HEIGHT = 180;
const palette = ['#2f6fd0', '#d1495b', '#2a9d8f', '#e9a23b', '#7b5ea7', '#6c757d', '#3d405b'];

// A uPlot plugin drawing the current frame as a vertical line (the cursor is the mouse's; this
// line is the player's, so both can be seen while hovering).
function currentFramePlugin(state) {
  return {
    hooks: {
      draw: [
        (u) => {
          const x = Math.round(u.valToPos(state.frame, 'x', true));
          const ctx = u.ctx;
          ctx.save();
          ctx.strokeStyle = '#1f2a37';
          ctx.lineWidth = Math.max(1, devicePixelRatio);
          ctx.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
          ctx.beginPath();
          ctx.moveTo(x, u.bbox.top);
          ctx.lineTo(x, u.bbox.top + u.bbox.height);
          ctx.stroke();
          ctx.restore();
        },
      ],
    },
  };
}

// Builds the plot in `container`; returns {update(frame), resize()}. `seek(frame)` is called on
// a click or drag. `frameCount` frames are plotted; missing values (null) leave gaps.
export function createErrorPlot(container, errors, frameCount, seek) {
  const xs = Array.from({ length: frameCount }, (_, i) => i);
  const data = [xs];
  const series = [{ label: 'frame' }];
  errors.series.forEach((s, k) => {
    const values = xs.map((i) => (i < s.values.length ? s.values[i] : null));
    data.push(values);
    series.push({
      label: s.name,
      stroke: palette[k % palette.length],
      width: 1.5,
      spanGaps: false,
      points: { show: false },
      value: (u, v) => (v == null ? '–' : v.toFixed(1)),
    });
  });
  const state = { frame: 0, hovering: false, dragging: false };
  const width = () => Math.max(200, container.clientWidth);
  const options = {
    width: width(),
    height: PLOT_HEIGHT,
    series,
    // Errors are distances: the axis starts at 0 so heights compare across series.
    scales: { x: { time: false }, y: { range: (u, min, max) => [0, max > 0 ? max * 1.08 : 1] } },
    axes: [
      // Frames are whole numbers: no 2.5 ticks.
      { label: 'frame', labelSize: 18, size: 36, incrs: [1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000, 10000, 20000, 50000] },
      { label: errors.label || 'error', labelSize: 18, size: 54 },
    ],
    cursor: { y: false, drag: { x: false, y: false }, points: { size: 6 } },
    legend: { live: true },
    plugins: [currentFramePlugin(state)],
  };
  const plot = new uPlot(options, data, container);

  const frameAt = (event) => {
    const rect = plot.over.getBoundingClientRect();
    const value = plot.posToVal(event.clientX - rect.left, 'x');
    return Math.min(frameCount - 1, Math.max(0, Math.round(value)));
  };
  plot.over.addEventListener('mousedown', (event) => {
    state.dragging = true;
    seek(frameAt(event));
  });
  plot.over.addEventListener('mousemove', (event) => {
    if (state.dragging && event.buttons & 1) seek(frameAt(event));
  });
  window.addEventListener('mouseup', () => {
    state.dragging = false;
  });
  plot.over.addEventListener('mouseenter', () => {
    state.hovering = true;
  });
  plot.over.addEventListener('mouseleave', () => {
    state.hovering = false;
    update(state.frame);
  });

  function update(frame) {
    state.frame = frame;
    plot.redraw(false, false);
    // Away from the mouse the cursor (and so the legend's values) follows the player.
    if (!state.hovering) plot.setCursor({ left: plot.valToPos(frame, 'x'), top: 10 });
  }
  update(0);
  return {
    update,
    resize() {
      plot.setSize({ width: width(), height: PLOT_HEIGHT });
      update(state.frame);
    },
    plot,
  };
}
