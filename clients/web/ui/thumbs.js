// Artifacts as object URLs. Every request carries the token (an <img src> could not), and a URL
// is fetched once per version of a job (its `updated` time), then reused.

const PREFERRED = ['canvas.png', 'reduced.png', 'view.png', 'left.png'];

/** The artifact that best shows what a job looks like, or null. */
export function thumbnailOf(job) {
  return PREFERRED.find((name) => job.artifacts?.includes(name)) ?? null;
}

export class ObjectUrls {
  constructor(api) {
    this.api = api;
    this.urls = new Map(); // key → Promise<string>
  }

  /** Resolves to an object URL of the artifact; `version` changes when the file may have changed. */
  get(jobId, name, version = '') {
    const key = `${jobId}/${name}@${version}`;
    if (!this.urls.has(key)) {
      const promise = this.api.blob(this.api.artifactPath(jobId, name)).then((blob) => URL.createObjectURL(blob));
      promise.catch(() => this.urls.delete(key));
      this.urls.set(key, promise);
    }
    return this.urls.get(key);
  }

  /** Revokes every URL (a view leaving). */
  clear() {
    for (const promise of this.urls.values()) promise.then((url) => URL.revokeObjectURL(url), () => {});
    this.urls.clear();
  }
}
