// The video half of the view: sssd's interactive frames as VP8 access units, decoded with
// WebCodecs (VideoDecoder) and handed to FrameView to draw on the same canvas as the JPEGs.
//
// Rules that keep the picture right:
// - Every access unit is decoded, in order: a delta frame needs the one before it, so unlike
//   JPEGs (latest wins) none may be skipped. Only the drawing is "newest wins" (FrameView).
// - A delta frame is decoded only after a keyframe: after a (re)connect, a resize or a decoder
//   error the stream waits for one and asks the server for it ({"type":"keyframe"}).
// - A decoder that keeps failing (three errors with no picture between them) gives up: the
//   page asks for JPEG again (onGiveUp).
//
// WebCodecs needs a secure context (https, or http on localhost) and a browser that has it;
// pickCodec() answers "jpeg" otherwise, and the page never asks for video.

const MAX_FAILURES = 3;

/** The first codec of the server's list that this browser decodes, else "jpeg". */
export async function pickCodec(offered = []) {
  if (typeof VideoDecoder === "undefined" || typeof EncodedVideoChunk === "undefined") return "jpeg";
  for (const codec of offered) {
    if (codec === "jpeg") continue;
    try {
      const { supported } = await VideoDecoder.isConfigSupported({ codec, optimizeForLatency: true });
      if (supported) return codec;
    } catch {
      // An unknown codec string: try the next one.
    }
  }
  return "jpeg";
}

export class VideoStream {
  /**
   * @param {object} o
   * @param {(source: VideoFrame, frame: object) => void} o.draw  draws one decoded picture
   * @param {() => void} o.requestKeyframe  asks the server for a keyframe
   * @param {() => void} o.giveUp  the decoder cannot be used: fall back to JPEG
   */
  constructor({ draw, requestKeyframe, giveUp }) {
    this.draw = draw;
    this.requestKeyframe = requestKeyframe;
    this.giveUp = giveUp;
    this.decoder = null;
    this.config = null; // { codec, codedWidth, codedHeight } the decoder is configured for
    this.waitingForKey = true;
    this.keyRequested = false; // asked for a keyframe since the last one
    this.pending = new Map(); // chunk timestamp -> frame header, until its picture comes out
    this.nextTimestamp = 0;
    this.failures = 0;
    this.decoded = 0;
    this.keyframes = 0;
    this.dropped = 0; // delta frames that could not be decoded (no keyframe before them)
  }

  /** A new session (reconnect): its stream starts with a keyframe, the old state is useless. */
  reset() {
    this.#closeDecoder();
    this.waitingForKey = true;
    this.keyRequested = false;
    this.failures = 0;
  }

  /** One video frame from the socket (decodeFrame's object). */
  decode(frame) {
    if (frame.keyframe) {
      this.keyframes += 1;
      const cfg = { codec: frame.codec, codedWidth: frame.width, codedHeight: frame.height };
      if (!this.decoder || !sameConfig(this.config, cfg)) this.#configure(cfg);
      this.waitingForKey = false;
      this.keyRequested = false;
    } else if (this.waitingForKey || !this.decoder) {
      this.dropped += 1;
      if (!this.keyRequested) {
        this.keyRequested = true;
        this.requestKeyframe();
      }
      return;
    }
    const timestamp = (this.nextTimestamp += 1000); // microseconds; only order matters
    this.pending.set(timestamp, frame);
    try {
      this.decoder.decode(
        new EncodedVideoChunk({ type: frame.keyframe ? "key" : "delta", timestamp, data: frame.data }),
      );
    } catch (e) {
      this.pending.delete(timestamp);
      this.#failed(e);
    }
  }

  #configure(config) {
    this.#closeDecoder();
    const decoder = new VideoDecoder({
      output: (picture) => {
        const frame = this.pending.get(picture.timestamp);
        this.pending.delete(picture.timestamp);
        try {
          // An older chunk still waiting would never come out now.
          for (const t of this.pending.keys()) if (t < picture.timestamp) this.pending.delete(t);
          if (frame) {
            this.failures = 0;
            this.decoded += 1;
            this.draw(picture, frame);
          }
        } finally {
          picture.close();
        }
      },
      error: (e) => {
        if (this.decoder === decoder) this.#failed(e);
      },
    });
    decoder.configure({ ...config, optimizeForLatency: true });
    this.decoder = decoder;
    this.config = config;
  }

  #failed(error) {
    console.warn(`sss: video decoder: ${error?.message ?? error}; asking for a keyframe`);
    this.#closeDecoder();
    this.waitingForKey = true;
    this.failures += 1;
    if (this.failures >= MAX_FAILURES) {
      console.warn("sss: the video decoder keeps failing; falling back to JPEG");
      this.giveUp();
    } else {
      this.keyRequested = true;
      this.requestKeyframe();
    }
  }

  #closeDecoder() {
    const d = this.decoder;
    this.decoder = null;
    this.config = null;
    this.pending.clear();
    if (d && d.state !== "closed") d.close();
  }
}

function sameConfig(a, b) {
  return a && a.codec === b.codec && a.codedWidth === b.codedWidth && a.codedHeight === b.codedHeight;
}
