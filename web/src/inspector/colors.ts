/**
 * Colours of the inspector: viridis (a perceptually uniform colour map, dark purple → yellow) for
 * distances, and a categorical palette for clips.
 */

/** viridis at 0, 0.1, …, 1 (matplotlib's). */
const VIRIDIS_STOPS = [
  0x440154, 0x482475, 0x414487, 0x355f8d, 0x2a788e, 0x21918c, 0x22a884, 0x44bf70, 0x7ad151, 0xbddf26,
  0xfde725,
];

/** 256 × RGB, interpolated between the stops. */
const VIRIDIS_LUT: Uint8ClampedArray = (() => {
  const lut = new Uint8ClampedArray(256 * 3);
  for (let n = 0; n < 256; n++) {
    const x = (n / 255) * (VIRIDIS_STOPS.length - 1);
    const k = Math.min(Math.floor(x), VIRIDIS_STOPS.length - 2);
    const t = x - k;
    const a = VIRIDIS_STOPS[k]!;
    const b = VIRIDIS_STOPS[k + 1]!;
    for (let c = 0; c < 3; c++) {
      const shift = 16 - 8 * c;
      const va = (a >> shift) & 255;
      const vb = (b >> shift) & 255;
      lut[n * 3 + c] = Math.round(va + (vb - va) * t);
    }
  }
  return lut;
})();

/** viridis at `t` in [0, 1] (clamped), as [r, g, b] bytes, written into `out` at `offset`. */
export function viridisInto(t: number, out: Uint8ClampedArray, offset: number): void {
  const n = Math.round(Math.min(1, Math.max(0, t)) * 255) * 3;
  out[offset] = VIRIDIS_LUT[n]!;
  out[offset + 1] = VIRIDIS_LUT[n + 1]!;
  out[offset + 2] = VIRIDIS_LUT[n + 2]!;
}

/** viridis at `t` in [0, 1] as a CSS colour. */
export function viridis(t: number, alpha = 1): string {
  const n = Math.round(Math.min(1, Math.max(0, t)) * 255) * 3;
  return `rgb(${VIRIDIS_LUT[n]} ${VIRIDIS_LUT[n + 1]} ${VIRIDIS_LUT[n + 2]} / ${alpha})`;
}

/** Tableau 10, then golden-angle hues: a colour per clip that neighbours can tell apart. */
const PALETTE = ['#4e79a7', '#f28e2b', '#e15759', '#76b7b2', '#59a14f', '#edc948', '#b07aa1', '#ff9da7', '#9c755f', '#86bcb6'];

export function clipColor(index: number): string {
  if (index < PALETTE.length) return PALETTE[index]!;
  const hue = (index * 137.508) % 360;
  return `hsl(${hue.toFixed(1)} 55% 52%)`;
}

/** A "nice" upper bound for a colour scale: 1, 2, 2.5, 5 × 10^n at or above `value`. */
export function niceCeil(value: number): number {
  if (!(value > 0) || !Number.isFinite(value)) return 1;
  const p = 10 ** Math.floor(Math.log10(value));
  for (const m of [1, 2, 2.5, 5, 10]) if (m * p >= value * 0.999) return m * p;
  return 10 * p;
}

/**
 * A horizontal colour legend: the viridis bar over [0, max] cm with ticks, and optionally a
 * marker at the threshold ("under the threshold" is left of it).
 */
export function drawLegend(canvas: HTMLCanvasElement, maxCm: number, thresholdCm: number | null): void {
  const cssWidth = canvas.clientWidth || 200;
  const cssHeight = canvas.clientHeight || 30;
  const ratio = Math.min(window.devicePixelRatio || 1, 2);
  canvas.width = Math.round(cssWidth * ratio);
  canvas.height = Math.round(cssHeight * ratio);
  const g = canvas.getContext('2d');
  if (!g) return;
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  g.clearRect(0, 0, cssWidth, cssHeight);
  const left = 6;
  const right = cssWidth - 22;
  const top = 2;
  const barHeight = 9;
  const width = Math.max(1, right - left);
  for (let x = 0; x < width; x++) {
    g.fillStyle = viridis(x / (width - 1));
    g.fillRect(left + x, top, 1.5, barHeight);
  }
  g.strokeStyle = 'rgb(0 0 0 / 0.25)';
  g.lineWidth = 1;
  g.strokeRect(left + 0.5, top + 0.5, width - 1, barHeight - 1);
  g.fillStyle = '#4b5565';
  g.font = '10px system-ui, sans-serif';
  g.textBaseline = 'top';
  const step = tickStep(maxCm);
  const even = Number.isFinite(step);
  const ticks: number[] = [];
  if (even) for (let n = 0; n * step <= maxCm * 1.0001; n++) ticks.push(n * step);
  else ticks.push(0, maxCm / 2, maxCm);
  ticks.forEach((value, n) => {
    const x = left + (width * value) / maxCm;
    g.fillRect(x - 0.5, top + barHeight, 1, 3);
    const first = n === 0;
    const last = n === ticks.length - 1;
    g.textAlign = first ? 'left' : last ? 'right' : 'center';
    g.fillText(formatCm(value), first ? x - 1 : last ? x + 2 : x, top + barHeight + 4);
  });
  g.textAlign = 'left';
  g.fillText('cm', right + 4, top);
  if (thresholdCm !== null && thresholdCm <= maxCm) {
    const x = left + (width * thresholdCm) / maxCm;
    g.fillStyle = '#e4572e';
    g.beginPath();
    g.moveTo(x, top + barHeight + 1);
    g.lineTo(x - 4, top - 2);
    g.lineTo(x + 4, top - 2);
    g.closePath();
    g.fill();
    g.fillRect(x - 1, top, 2, barHeight);
  }
}

/** A tick spacing for [0, max]: a 1, 2, 2.5 or 5 × 10^n step that divides max into 3 to 6
 *  parts, or NaN when none does (then the ticks are 0, max/2, max). */
function tickStep(max: number): number {
  const p = 10 ** Math.floor(Math.log10(max));
  for (const scale of [p / 10, p, p * 10]) {
    for (const m of [1, 2, 2.5, 5]) {
      const step = m * scale;
      const parts = max / step;
      if (parts >= 3 && parts <= 6 && Math.abs(parts - Math.round(parts)) < 1e-6) return step;
    }
  }
  return Number.NaN;
}

export function formatCm(value: number): string {
  if (value === 0) return '0';
  // (Tenths up to 100 cm: a threshold the core chose, 20.3 cm, reads as it is.)
  const digits = value < 1 ? 2 : value < 100 ? 1 : 0;
  return String(Number(value.toFixed(digits)));
}

/** Sizes a canvas's backing store to its CSS size (capped pixel ratio); returns a 2D context in
 *  CSS pixels, or null. */
export function fitCanvas(canvas: HTMLCanvasElement, cssWidth: number, cssHeight: number): CanvasRenderingContext2D | null {
  const ratio = Math.min(window.devicePixelRatio || 1, 2);
  const w = Math.max(1, Math.round(cssWidth * ratio));
  const h = Math.max(1, Math.round(cssHeight * ratio));
  if (canvas.width !== w) canvas.width = w;
  if (canvas.height !== h) canvas.height = h;
  canvas.style.height = `${cssHeight}px`;
  const g = canvas.getContext('2d');
  if (!g) return null;
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  return g;
}
