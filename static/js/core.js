// The core's WebAssembly module behind one function: `call(op, body)` writes the operation's name
// and its request JSON into the module's memory, runs it, and reads back the status and the
// response JSON — the bytes the server sends for the same request to /api/{op}. Used on the
// page's main thread (the analysis, on every input) and in the workers (everything heavier).

const enc = new TextEncoder();
const dec = new TextDecoder();

/**
 * An instance of the compiled module, ready to call. `onProgress(done, total)` hears how far a
 * long search is (the module's `host.progress` import, called during `raw`).
 */
export async function instantiate(module, onProgress = () => {}) {
  const { exports } = await WebAssembly.instantiate(module, { host: { progress: (done, total) => onProgress(done, total) } });
  return bind(exports);
}

function bind(x) {
  const put = (bytes) => {
    const ptr = x.alloc(bytes.length);
    new Uint8Array(x.memory.buffer, ptr, bytes.length).set(bytes);
    return [ptr, bytes.length];
  };
  return {
    /** {status, bytes}: the answer to `op` on the JSON text `body`. Throws if the module traps. */
    raw(op, body) {
      const name = put(enc.encode(op));
      const req = put(enc.encode(body));
      try {
        const status = x.call(name[0], name[1], req[0], req[1]);
        // Copied out: the module's memory may grow (and move) on the next call.
        const bytes = new Uint8Array(x.memory.buffer, x.out_ptr(), x.out_len()).slice();
        return { status, bytes };
      } finally {
        x.dealloc(name[0], name[1]);
        x.dealloc(req[0], req[1]);
      }
    },
  };
}

/** {ok, status, body} from a raw answer, as a fetch of the server would give. */
export function parse({ status, bytes }) {
  return { ok: status < 400, status, body: JSON.parse(dec.decode(bytes)) };
}
