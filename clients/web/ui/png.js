// An 8-bit greyscale PNG from a canvas's pixels, compressed by the browser's own CompressionStream. Chromium's
// canvas.toBlob / OffscreenCanvas.convertToBlob encode in an idle task and, on a busy page, wait
// up to a second for one (measured: 1008–1016 ms, three runs of four, in e2e.web.editor); this
// does not wait.

const SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];

let crcTable = null;

function crc32(bytes, crc = 0xffffffff) {
  crcTable ??= Uint32Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  for (let i = 0; i < bytes.length; ++i) crc = crcTable[(crc ^ bytes[i]) & 0xff] ^ (crc >>> 8);
  return crc;
}

function chunk(type, data) {
  const out = new Uint8Array(12 + data.length);
  const view = new DataView(out.buffer);
  view.setUint32(0, data.length);
  for (let i = 0; i < 4; ++i) out[4 + i] = type.charCodeAt(i);
  out.set(data, 8);
  view.setUint32(8 + data.length, (crc32(out.subarray(4, 8 + data.length)) ^ 0xffffffff) >>> 0);
  return out;
}

/** zlib ("deflate" in CompressionStream's terms: what a PNG's IDAT holds). */
async function zlib(bytes) {
  // Written straight in: through Blob.stream() the same bytes took 9–29 ms instead of 2–6.
  const stream = new CompressionStream('deflate');
  const writer = stream.writable.getWriter();
  writer.write(bytes);
  writer.close();
  return new Uint8Array(await new Response(stream.readable).arrayBuffer());
}

/**
 * The red channel of RGBA pixels (ImageData.data) as a greyscale PNG.
 * @returns {Promise<Blob>} image/png
 */
export async function greyPng(width, height, rgba) {
  // Each row is its filter byte (0: none) and its pixels.
  const raw = new Uint8Array((width + 1) * height);
  for (let y = 0, i = 0, o = 0; y < height; ++y) {
    raw[o++] = 0;
    for (let x = 0; x < width; ++x, i += 4) raw[o++] = rgba[i];
  }
  const idat = await zlib(raw);
  const header = new Uint8Array(13);
  const view = new DataView(header.buffer);
  view.setUint32(0, width);
  view.setUint32(4, height);
  header.set([8, 0, 0, 0, 0], 8); // 8 bits, greyscale, deflate, adaptive filtering, no interlace
  return new Blob([new Uint8Array(SIGNATURE), chunk('IHDR', header), chunk('IDAT', idat), chunk('IEND', new Uint8Array(0))], { type: 'image/png' });
}
