// A job's live events over WebSocket, kept alive across dropped connections and server restarts:
// it reconnects with exponential backoff and asks for everything after the last seq it saw
// (?since=), so no stage, progress or job event is lost and none is shown twice.

import { EventType } from './event_types.js';
export class EventStream {
  /**
   * @param {import('./api.js').Api} api
   * @param {string} jobId  empty for every job's events
   * @param {object} handlers
   * @param {number} handlers.since  the seq already known (e.g. the job's last_seq over HTTP)
   * @param {(event: object) => void} handlers.onEvent  every text event, snapshot and resync included
   * @param {(event: object, png: ArrayBuffer) => void} handlers.onSnapshot  a snapshot with its PNG
   * @param {(state: string) => void} handlers.onState  connecting | open | reconnecting | closed
   */
  constructor(api, jobId, { since = null, onEvent, onSnapshot, onState, minDelayMs = 400, maxDelayMs = 8000 }) {
    this.api = api;
    this.jobId = jobId;
    this.lastSeq = since;
    this.onEvent = onEvent ?? (() => {});
    this.onSnapshot = onSnapshot ?? (() => {});
    this.onState = onState ?? (() => {});
    this.minDelayMs = minDelayMs;
    this.maxDelayMs = maxDelayMs;
    this.failures = 0;
    this.reconnects = 0;
    this.state = 'closed';
    this.socket = null;
    this.timer = null;
    this.stopped = true;
  }

  start() {
    this.stopped = false;
    this.connect();
  }

  stop() {
    this.stopped = true;
    clearTimeout(this.timer);
    if (this.socket) {
      this.socket.onclose = null;
      this.socket.close(1000, 'done');
      this.socket = null;
    }
    this.setState('closed');
  }

  /**
   * Resume from an older seq right away: a server that crashed and restarted may hand out again
   * seqs it had used for events it never stored (progress, snapshots), so `lastSeq` can be ahead of it.
   */
  rewind(seq) {
    this.lastSeq = seq;
    if (this.stopped) return;
    clearTimeout(this.timer);
    if (this.socket) {
      this.socket.onclose = null;
      this.socket.close(1000, 'rewind');
      this.socket = null;
    }
    this.connect();
  }

  setState(state) {
    this.state = state;
    this.onState(state);
  }

  connect() {
    this.setState(this.reconnects === 0 && this.failures === 0 ? 'connecting' : 'reconnecting');
    const socket = new WebSocket(this.api.eventsUrl(this.jobId, this.lastSeq));
    socket.binaryType = 'arraybuffer';
    this.socket = socket;
    let pendingSnapshot = null;
    let openedAt = 0;
    socket.onopen = () => {
      openedAt = performance.now();
      this.setState('open');
    };
    socket.onmessage = (message) => {
      if (typeof message.data !== 'string') {
        // The binary frame right after a snapshot event is its PNG.
        if (pendingSnapshot) this.onSnapshot(pendingSnapshot, message.data);
        pendingSnapshot = null;
        return;
      }
      let event;
      try {
        event = JSON.parse(message.data);
      } catch {
        return;
      }
      pendingSnapshot = event.type === EventType.snapshot ? event : null;
      // Arm state is latest-wins and not kept for replay: its seq neither resumes the stream nor
      // hides other events; the arm panel drops an arm event older than the one it shows.
      if (event.type === EventType.arm) {
        this.onEvent(event);
        return;
      }
      // A replay after reconnecting may repeat the newest snapshot; other events are never repeated.
      if (event.type !== EventType.snapshot && this.lastSeq !== null && event.seq <= this.lastSeq) return;
      if (typeof event.seq === 'number') this.lastSeq = Math.max(this.lastSeq ?? 0, event.seq);
      this.onEvent(event);
    };
    socket.onclose = () => {
      this.socket = null;
      if (this.stopped) return;
      // A connection that stayed up for a while was healthy: start the backoff over.
      if (openedAt && performance.now() - openedAt > 5000) this.failures = 0;
      const delay = Math.min(this.maxDelayMs, this.minDelayMs * 2 ** this.failures);
      ++this.failures;
      ++this.reconnects;
      this.setState('reconnecting');
      this.timer = setTimeout(() => this.connect(), delay * (0.75 + Math.random() * 0.5));
    };
  }
}
