// What a person marks on a job's view to correct its cut: one box and any number of foreground /
// background scribbles, as a list of operations so that undo is "drop the last one" and clear is
// an operation too (undone like any other). Everything is in view.png's pixels; the scribbles go
// to the server as a PNG of the view's size: grey 128 unmarked, 255 foreground, 0 background
// (POST /v1/jobs/{id}:rerun, field `scribbles`).

import { greyPng } from './png.js';

/** The brush width of a scribble, in view pixels (fixed: a drawn line is that wide whatever the zoom). */
export const BRUSH_PX = 9;
/** A box narrower or lower than this is a click, not a box. */
export const MIN_BOX_PX = 6;

export const MARK_GREY = { unmarked: 128, fg: 255, bg: 0 };

export class CutMarks {
  constructor() {
    this.ops = []; // {type: 'box', rect} | {type: 'scribble', label: 'fg'|'bg', points: [[x, y]…]} | {type: 'clear'}
  }

  /** The operations since the last clear. */
  get active() {
    const start = this.ops.findLastIndex((op) => op.type === 'clear');
    return this.ops.slice(start + 1);
  }

  /** The newest box, {x, y, width, height}, or null. */
  get box() {
    return this.active.findLast((op) => op.type === 'box')?.rect ?? null;
  }

  get scribbles() {
    return this.active.filter((op) => op.type === 'scribble');
  }

  get empty() {
    return !this.box && this.scribbles.length === 0;
  }

  add(op) {
    this.ops.push(op);
  }

  /** Drops the last operation; false when there was none. */
  undo() {
    return this.ops.pop() !== undefined;
  }

  /** Clears what is marked (undoable); false when nothing was. */
  clear() {
    if (this.empty) return false;
    this.ops.push({ type: 'clear' });
    return true;
  }

  /** The box as the form field wants it ("x,y,width,height"), or null. */
  boxField() {
    const b = this.box;
    return b ? `${b.x},${b.y},${b.width},${b.height}` : null;
  }

  summary() {
    const s = this.scribbles;
    return { box: this.boxField(), fg: s.filter((o) => o.label === 'fg').length, bg: s.filter((o) => o.label === 'bg').length, ops: this.ops.length };
  }
}

/** The box spanned by two corners, whole pixels inside a width × height view; null when too small. */
export function boxFrom(a, b, width, height) {
  const clamp = (v, max) => Math.max(0, Math.min(max, Math.round(v)));
  const x0 = clamp(Math.min(a[0], b[0]), width);
  const y0 = clamp(Math.min(a[1], b[1]), height);
  const x1 = clamp(Math.max(a[0], b[0]), width);
  const y1 = clamp(Math.max(a[1], b[1]), height);
  if (x1 - x0 < MIN_BOX_PX || y1 - y0 < MIN_BOX_PX) return null;
  return { x: x0, y: y0, width: x1 - x0, height: y1 - y0 };
}

/** One scribble as a round-capped polyline (a single point is a dot) in the context's current style. */
export function traceScribble(ctx, points, width = BRUSH_PX) {
  if (points.length === 0) return;
  ctx.lineWidth = width;
  ctx.lineCap = 'round';
  ctx.lineJoin = 'round';
  ctx.beginPath();
  if (points.length === 1) {
    ctx.arc(points[0][0], points[0][1], width / 2, 0, 2 * Math.PI);
    ctx.fill();
    return;
  }
  ctx.moveTo(points[0][0], points[0][1]);
  for (const [x, y] of points.slice(1)) ctx.lineTo(x, y);
  ctx.stroke();
}

function grey(v) {
  return `rgb(${v} ${v} ${v})`;
}

/**
 * The scribbles as the server reads them: a PNG of the view's size, drawn on an offscreen canvas
 * (grey 128 everywhere, then each scribble in order, a later one over an earlier). Resolves to
 * null when there is no scribble. Antialiased edges fall between the server's thresholds (≥ 192
 * foreground, ≤ 63 background) or on the stroke's side of them, so they mark nothing new.
 */
export async function scribblesPng(marks, width, height) {
  const scribbles = marks.scribbles;
  if (scribbles.length === 0) return null;
  // Read back at once: a canvas kept in memory, not on the GPU.
  const ctx = new OffscreenCanvas(width, height).getContext('2d', { willReadFrequently: true });
  ctx.fillStyle = grey(MARK_GREY.unmarked);
  ctx.fillRect(0, 0, width, height);
  for (const s of scribbles) {
    ctx.strokeStyle = ctx.fillStyle = grey(MARK_GREY[s.label]);
    traceScribble(ctx, s.points);
  }
  return greyPng(width, height, ctx.getImageData(0, 0, width, height).data);
}
