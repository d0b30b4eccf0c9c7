// The Easel HTTP API as the dashboard uses it: JSON in and out, RFC 9457 problems turned into
// ApiError, and the bearer token asked for once when the server answers 401.

const TOKEN_KEY = 'easel.token';

/** A refused request: `problem` is the server's problem+json (or one made from the status). */
export class ApiError extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem;
  }
}

async function problemOf(response) {
  const type = response.headers.get('content-type') || '';
  let problem = null;
  try {
    if (type.includes('json')) problem = await response.json();
    else {
      const text = await response.text();
      problem = { detail: text.slice(0, 500) };
    }
  } catch {
    problem = {};
  }
  return {
    type: problem.type || 'about:blank',
    title: problem.title || response.statusText || `HTTP ${response.status}`,
    status: problem.status || response.status,
    detail: problem.detail || '',
    errors: Array.isArray(problem.errors) ? problem.errors : [],
  };
}

export class Api {
  /**
   * @param {object} options
   * @param {() => Promise<string|null>} options.askToken  called on 401; resolves to the token to
   *   retry with, or null to give up
   */
  constructor({ askToken }) {
    this.askToken = askToken;
    this.pendingAsk = null;
  }

  get token() {
    return sessionStorage.getItem(TOKEN_KEY) || '';
  }

  set token(value) {
    if (value) sessionStorage.setItem(TOKEN_KEY, value);
    else sessionStorage.removeItem(TOKEN_KEY);
  }

  /** fetch() with the token; on 401 asks for a token once and retries. Resolves to the Response. */
  async fetch(path, init = {}) {
    for (let attempt = 0; ; ++attempt) {
      const headers = new Headers(init.headers || {});
      if (this.token) headers.set('Authorization', `Bearer ${this.token}`);
      const response = await fetch(path, { ...init, headers });
      if (response.status !== 401) {
        if (!response.ok) throw new ApiError(response.status, await problemOf(response));
        return response;
      }
      const problem = await problemOf(response);
      if (attempt >= 2) throw new ApiError(401, problem);
      // Several requests may hit the 401 together: they share one prompt.
      this.pendingAsk ??= this.askToken(problem).finally(() => (this.pendingAsk = null));
      const token = await this.pendingAsk;
      if (!token) throw new ApiError(401, problem);
      this.token = token;
    }
  }

  async json(path, init) {
    return (await this.fetch(path, init)).json();
  }

  async blob(path) {
    return (await this.fetch(path)).blob();
  }

  async text(path) {
    return (await this.fetch(path)).text();
  }

  async arrayBuffer(path) {
    return (await this.fetch(path)).arrayBuffer();
  }

  listJobs(limit = 50) {
    return this.json(`/v1/jobs?limit=${limit}`);
  }

  job(id) {
    return this.json(`/v1/jobs/${id}`);
  }

  /** POST /v1/jobs with a FormData; resolves to the job. */
  submit(form) {
    return this.json('/v1/jobs', { method: 'POST', body: form });
  }

  /** POST /v1/jobs/{id}:{verb} (cancel, pause, resume); resolves to the job. */
  act(id, verb) {
    return this.json(`/v1/jobs/${id}:${verb}`, { method: 'POST' });
  }

  artifactPath(id, name) {
    return `/v1/jobs/${id}/artifacts/${encodeURIComponent(name)}`;
  }

  /** The WebSocket URL of a job's events (browsers cannot set headers there: the token goes in the query). */
  eventsUrl(id, since) {
    const url = new URL(id ? `/v1/jobs/${id}/events` : '/v1/events', location.href);
    url.protocol = location.protocol === 'https:' ? 'wss:' : 'ws:';
    if (since !== null && since !== undefined) url.searchParams.set('since', String(since));
    if (this.token) url.searchParams.set('access_token', this.token);
    return url.toString();
  }
}
