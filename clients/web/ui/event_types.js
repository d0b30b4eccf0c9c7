// The types of the server's events, as protocol/openapi.yaml names them (Event's discriminator):
// the dashboard compares against these and nowhere spells a type itself. The protocol test
// unit.protocol.client_event_types checks this list against the document.

export const EventType = Object.freeze({
  stage: 'stage',
  progress: 'progress',
  log: 'log',
  job: 'job',
  snapshot: 'snapshot',
  resync: 'resync',
  arm: 'arm',
  canvasRequested: 'canvas-requested',
  canvasReceived: 'canvas-received',
  captureStarted: 'capture-started',
  captureDone: 'capture-done',
  captureFailed: 'capture-failed',
});
