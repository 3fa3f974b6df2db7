/**
 * A distance matrix as a heat map (Canvas 2D, viridis: dark = similar), with its local minima
 * as dots (those under the threshold highlighted) and, for the overview, the clip boundaries.
 * Rows run down (frame i of clip A), columns across (frame j of clip B).
 */

import { fitCanvas, viridisInto } from './colors';

export interface HeatMinimum {
  row: number;
  col: number;
  cm: number;
  /** Under the threshold: a transition candidate. */
  under: boolean;
}

export interface HeatData {
  /** rows × cols RMS metres, row-major; NaN = no window fits there. */
  values: Float32Array;
  rows: number;
  cols: number;
  /** The colour scale's top, cm. */
  maxCm: number;
  minima: HeatMinimum[];
  /** Clip boundaries (overview): the first cell of each clip, with its name. */
  boundaries: { start: number; name: string }[] | null;
  /** Text for the cell under the pointer. */
  describe(row: number, col: number, cm: number): string;
}

const MARGIN_LEFT = 30;
const MARGIN_TOP = 14;
const NO_WINDOW = [236, 239, 243];

export class HeatMap {
  /** A cell was clicked. */
  onPick: ((row: number, col: number) => void) | null = null;
  private data: HeatData | null = null;
  private image: HTMLCanvasElement | null = null;
  private cell = 1;
  private maxWidth: number;

  constructor(
    private readonly canvas: HTMLCanvasElement,
    private readonly readout: HTMLElement,
    private readonly maxHeight: number,
  ) {
    this.maxWidth = 0;
    canvas.addEventListener('pointermove', (event) => this.hover(event));
    canvas.addEventListener('pointerleave', () => {
      this.readout.textContent = this.readout.dataset['idle'] ?? '';
    });
    canvas.addEventListener('click', (event) => {
      const at = this.cellAt(event);
      if (at) this.onPick?.(at.row, at.col);
    });
    new ResizeObserver(() => this.draw()).observe(canvas.parentElement ?? canvas);
  }

  set(data: HeatData | null): void {
    this.data = data;
    this.image = data ? render(data) : null;
    this.draw();
  }

  /** Redraws the overlays (the threshold changed: which minima are "under" it). */
  setMinima(minima: HeatMinimum[]): void {
    if (!this.data) return;
    this.data.minima = minima;
    this.draw();
  }

  /** The centre of a cell in CSS px from the canvas's corner (tests click minima with it). */
  cellPoint(row: number, col: number): { x: number; y: number } {
    return { x: MARGIN_LEFT + (col + 0.5) * this.cell, y: MARGIN_TOP + (row + 0.5) * this.cell };
  }

  draw(): void {
    const d = this.data;
    const parentWidth = this.canvas.parentElement?.clientWidth ?? 0;
    this.maxWidth = Math.max(60, parentWidth - MARGIN_LEFT - 8);
    if (!d || !this.image || parentWidth === 0) {
      const g = fitCanvas(this.canvas, Math.max(1, parentWidth), 40);
      g?.clearRect(0, 0, parentWidth, 40);
      return;
    }
    this.cell = Math.min(this.maxWidth / d.cols, this.maxHeight / d.rows);
    const w = d.cols * this.cell;
    const h = d.rows * this.cell;
    const cssW = MARGIN_LEFT + w + 4;
    const cssH = MARGIN_TOP + h + 4;
    this.canvas.style.width = `${cssW}px`;
    const g = fitCanvas(this.canvas, cssW, cssH);
    if (!g) return;
    g.clearRect(0, 0, cssW, cssH);
    // Crisp cells when enlarging; smoothed when shrinking (no moiré from dropped rows).
    g.imageSmoothingEnabled = this.cell < 1;
    g.drawImage(this.image, MARGIN_LEFT, MARGIN_TOP, w, h);

    g.font = '10px system-ui, sans-serif';
    g.fillStyle = '#6b7685';
    if (d.boundaries) {
      g.strokeStyle = 'rgb(255 255 255 / 0.85)';
      g.lineWidth = 1;
      g.beginPath();
      for (const b of d.boundaries) {
        if (b.start === 0) continue;
        const x = MARGIN_LEFT + b.start * this.cell;
        const y = MARGIN_TOP + b.start * this.cell;
        g.moveTo(Math.round(x) + 0.5, MARGIN_TOP);
        g.lineTo(Math.round(x) + 0.5, MARGIN_TOP + h);
        g.moveTo(MARGIN_LEFT, Math.round(y) + 0.5);
        g.lineTo(MARGIN_LEFT + w, Math.round(y) + 0.5);
      }
      g.stroke();
      // Clip numbers along both edges where there is room.
      g.textAlign = 'center';
      g.textBaseline = 'alphabetic';
      d.boundaries.forEach((b, n) => {
        const end = d.boundaries?.[n + 1]?.start ?? d.cols;
        const span = (end - b.start) * this.cell;
        if (span < 11) return;
        const mid = (b.start + end) / 2;
        g.fillText(String(n + 1), MARGIN_LEFT + mid * this.cell, MARGIN_TOP - 3);
        g.save();
        g.textAlign = 'right';
        g.textBaseline = 'middle';
        g.fillText(String(n + 1), MARGIN_LEFT - 4, MARGIN_TOP + mid * this.cell);
        g.restore();
      });
    } else {
      // Frame ticks: 0 and the last frame on both axes.
      g.textBaseline = 'alphabetic';
      g.textAlign = 'left';
      g.fillText('0', MARGIN_LEFT, MARGIN_TOP - 3);
      g.textAlign = 'right';
      g.fillText(String(d.cols - 1), MARGIN_LEFT + w, MARGIN_TOP - 3);
      g.textBaseline = 'top';
      g.fillText('0', MARGIN_LEFT - 4, MARGIN_TOP);
      g.textBaseline = 'bottom';
      g.fillText(String(d.rows - 1), MARGIN_LEFT - 4, MARGIN_TOP + h);
      g.save();
      g.translate(9, MARGIN_TOP + h / 2);
      g.rotate(-Math.PI / 2);
      g.textAlign = 'center';
      g.textBaseline = 'middle';
      g.fillText('frame i of A', 0, 0);
      g.restore();
      g.textAlign = 'center';
      g.textBaseline = 'alphabetic';
      g.fillText('frame j of B', MARGIN_LEFT + w / 2, MARGIN_TOP - 3);
    }

    // Minima: hollow white rings, candidates under the threshold as filled orange dots on top.
    const radius = Math.max(2, Math.min(4, this.cell * 1.2));
    g.lineWidth = 1;
    g.strokeStyle = 'rgb(255 255 255 / 0.75)';
    g.beginPath();
    for (const m of d.minima) {
      if (m.under) continue;
      const { x, y } = this.cellPoint(m.row, m.col);
      g.moveTo(x + radius * 0.7, y);
      g.arc(x, y, radius * 0.7, 0, Math.PI * 2);
    }
    g.stroke();
    g.fillStyle = '#ff6a3d';
    g.strokeStyle = '#ffffff';
    for (const m of d.minima) {
      if (!m.under) continue;
      const { x, y } = this.cellPoint(m.row, m.col);
      g.beginPath();
      g.arc(x, y, radius, 0, Math.PI * 2);
      g.fill();
      g.stroke();
    }
  }

  private cellAt(event: MouseEvent): { row: number; col: number } | null {
    const d = this.data;
    if (!d) return null;
    const r = this.canvas.getBoundingClientRect();
    const col = Math.floor((event.clientX - r.left - this.canvas.clientLeft - MARGIN_LEFT) / this.cell);
    const row = Math.floor((event.clientY - r.top - this.canvas.clientTop - MARGIN_TOP) / this.cell);
    if (row < 0 || col < 0 || row >= d.rows || col >= d.cols) return null;
    return { row, col };
  }

  private hover(event: PointerEvent): void {
    const d = this.data;
    const at = this.cellAt(event);
    if (!d || !at) {
      this.readout.textContent = this.readout.dataset['idle'] ?? '';
      return;
    }
    const v = d.values[at.row * d.cols + at.col] ?? Number.NaN;
    this.readout.textContent = d.describe(at.row, at.col, v * 100);
  }
}

/** The matrix as an image, one pixel per cell. */
function render(d: HeatData): HTMLCanvasElement {
  const image = document.createElement('canvas');
  image.width = Math.max(1, d.cols);
  image.height = Math.max(1, d.rows);
  const g = image.getContext('2d');
  if (!g) return image;
  const pixels = g.createImageData(image.width, image.height);
  const out = pixels.data;
  const n = d.rows * d.cols;
  for (let k = 0; k < n; k++) {
    const v = d.values[k] ?? Number.NaN;
    const o = k * 4;
    if (Number.isNaN(v)) {
      out[o] = NO_WINDOW[0]!;
      out[o + 1] = NO_WINDOW[1]!;
      out[o + 2] = NO_WINDOW[2]!;
    } else {
      viridisInto((v * 100) / d.maxCm, out, o);
    }
    out[o + 3] = 255;
  }
  g.putImageData(pixels, 0, 0);
  return image;
}

/** The colour scale's top for a matrix: its median (cm), at most 50 cm, so the valleys (where
 *  transitions are) get most of the colours; larger values show as the top colour. */
export function scaleTop(values: Float32Array): number {
  const finite: number[] = [];
  const step = Math.max(1, Math.floor(values.length / 20000));
  for (let k = 0; k < values.length; k += step) {
    const v = values[k]!;
    if (Number.isFinite(v)) finite.push(v * 100);
  }
  if (finite.length === 0) return 10;
  finite.sort((a, b) => a - b);
  return Math.min(50, finite[Math.floor(finite.length * 0.5)] ?? 10);
}
