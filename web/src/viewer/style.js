// The viewer page's CSS (docs/cli.md §Pages), kept in a .js module so that cmake/DuetWeb.cmake's
// dependency glob (web/src/*.js) rebuilds the bundle when it changes. uPlot's own CSS is added
// beside it from node_modules (see viewer.js).
export const viewerCss = `
:root {
  --dv-bg: #eef1f5;
  --dv-panel: #ffffff;
  --dv-ink: #1f2a37;
  --dv-muted: #5b6675;
  --dv-line: #d5dbe3;
  --dv-accent: #2f6fd0;
}
html, body { margin: 0; height: 100%; background: var(--dv-bg); color: var(--dv-ink);
  font: 14px/1.4 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; }
.dv-app { display: flex; flex-direction: column; height: 100vh; min-height: 560px; box-sizing: border-box;
  padding: 12px 16px 16px; gap: 8px; }
.dv-head { display: flex; align-items: baseline; flex-wrap: wrap; gap: 6px 18px; }
.dv-head h1 { font-size: 18px; font-weight: 600; margin: 0; }
.dv-people { display: flex; gap: 14px; color: var(--dv-muted); }
.dv-person { display: inline-flex; align-items: center; gap: 6px; }
.dv-swatch { width: 12px; height: 12px; border-radius: 50%; display: inline-block;
  box-shadow: inset 0 0 0 1px rgba(0,0,0,.15); }
.dv-note { color: #8a5a00; background: #fff6e0; border: 1px solid #f0d9a0; border-radius: 6px;
  padding: 4px 10px; font-size: 13px; }
.dv-stage { position: relative; flex: 1 1 auto; min-height: 260px;
  border: 1px solid var(--dv-line); border-radius: 8px; overflow: hidden; }
.dv-stage canvas { display: block; width: 100%; height: 100%; outline: none; }
.dv-hint { position: absolute; right: 10px; bottom: 8px; font-size: 12px; color: var(--dv-muted);
  background: rgba(255,255,255,.7); padding: 2px 8px; border-radius: 4px; pointer-events: none; }
.dv-controls { display: flex; align-items: center; gap: 12px; background: var(--dv-panel);
  border: 1px solid var(--dv-line); border-radius: 8px; padding: 6px 12px; }
.dv-play { width: 34px; height: 30px; border: 0; border-radius: 6px; background: var(--dv-accent);
  color: #fff; font-size: 15px; cursor: pointer; flex: none; }
.dv-play:hover { filter: brightness(1.1); }
.dv-play:focus-visible, .dv-range:focus-visible, .dv-speed:focus-visible {
  outline: 2px solid var(--dv-accent); outline-offset: 2px; }
.dv-range { flex: 1 1 auto; accent-color: var(--dv-accent); min-width: 80px; }
.dv-label { font-variant-numeric: tabular-nums; color: var(--dv-muted); white-space: nowrap;
  min-width: 17ch; text-align: right; }
.dv-speed { border: 1px solid var(--dv-line); border-radius: 6px; background: #fff;
  color: var(--dv-ink); padding: 3px 4px; }
.dv-plot { background: var(--dv-panel); border: 1px solid var(--dv-line); border-radius: 8px;
  padding: 6px 8px 2px; }
.dv-plot-title { font-size: 13px; color: var(--dv-muted); margin: 0 0 2px 4px; }
.dv-plot .u-over { cursor: pointer; }
.dv-plot .u-legend { font-size: 12px; }
`;
