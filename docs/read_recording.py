"""Frame K of a ballast recording (.xva, docs/recording.md) as numpy arrays.
Usage: python3 read_recording.py FILE K   (prints the frame's time, ids and first pose)"""
import json, struct, sys, zlib
import numpy as np

ARRAYS = [("id", "<u8", 1, "n"), ("fraction", "<u2", 1, "n"), ("vertices", "<u2", 1, "n"),
          ("pose", "<f8", 3, "n"), ("velocity", "<f8", 3, "n"), ("acceleration", "<f8", 3, "n"),
          ("force_factor", "<f8", 1, "n"), ("bodies", "<f8", 3, "nb"),
          ("a", "<u4", 1, "nc"), ("b", "<u4", 1, "nc"), ("normal_force", "<f8", 1, "nc")]

def read_frame(path, k):
    data = open(path, "rb").read()
    assert data[:8] == b"MBSXVA\r\n", "not a recording"
    version, n = struct.unpack_from("<II", data, 8)
    header, at, found = json.loads(data[16:16 + n]), 16 + n, 0
    while at + 24 <= len(data):  # chunk: tag, raw and packed length, crc32, time
        tag, raw_len, packed_len, crc, t = struct.unpack_from("<4sIIId", data, at)
        body = data[at + 24:at + 24 + packed_len]
        if len(body) < packed_len:
            break  # a run killed while writing: the complete frames before it read
        at += 24 + packed_len
        if tag == b"FRAM" and found == k:
            assert zlib.crc32(body) == crc, "damaged frame"
            return header, parse(zlib.decompress(body))
        found += tag == b"FRAM"
    raise IndexError(f"no frame {k}: the recording has {found}")

def parse(raw):
    t, step, n, nb, nc, s = struct.unpack_from("<dQIIIH", raw, 0)
    frame, at, count = {"t": t, "step": step, "stage": raw[30:30 + s].decode()}, 30 + s, dict(n=n, nb=nb, nc=nc)
    for name, dtype, width, of in ARRAYS:
        a = np.frombuffer(raw, dtype, width * count[of], at)
        frame[name], at = (a.reshape(-1, 3) if width == 3 else a), at + a.nbytes
    return frame

if __name__ == "__main__":
    header, f = read_frame(sys.argv[1], int(sys.argv[2]))
    print(json.dumps({"model": header["model"], "t": f["t"], "stage": f["stage"], "id": f["id"].tolist(),
                      "pose0": f["pose"][0].tolist(), "contacts": len(f["a"]), "bodies": f["bodies"].shape[0]}))
