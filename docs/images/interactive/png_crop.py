# Crop (and optionally upscale bilinearly, as a browser scales a smaller frame) PNGs written by
# sss-render: png_crop.py IN.png OUT.png X Y W H [SCALE]. X Y W H in the output's pixels.
import sys, zlib, struct
def read_png(path):
    d = open(path, 'rb').read()
    assert d[:8] == b'\x89PNG\r\n\x1a\n'
    pos, idat, w = 8, b'', 0
    while pos < len(d):
        n = struct.unpack('>I', d[pos:pos+4])[0]; t = d[pos+4:pos+8]; c = d[pos+8:pos+8+n]; pos += 12 + n
        if t == b'IHDR': w, h, bits, ct = struct.unpack('>IIBB', c[:10]); assert bits == 8
        elif t == b'IDAT': idat += c
    ch = {2: 3, 6: 4}[ct]
    raw = zlib.decompress(idat); stride = w * ch; rows = []; prev = bytearray(stride); i = 0
    for y in range(h):
        f = raw[i]; line = bytearray(raw[i+1:i+1+stride]); i += 1 + stride
        for x in range(stride):
            a = line[x-ch] if x >= ch else 0; b = prev[x]; cc = prev[x-ch] if x >= ch else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + ((a + b) >> 1)) & 255
            elif f == 4:
                p = a + b - cc; pa, pb, pc = abs(p-a), abs(p-b), abs(p-cc)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else cc)) & 255
        rows.append(line); prev = line
    return w, h, ch, rows
def write_png(path, w, h, rows):
    raw = b''.join(b'\x00' + bytes(r) for r in rows)
    def chunk(t, c): return struct.pack('>I', len(c)) + t + c + struct.pack('>I', zlib.crc32(t + c) & 0xffffffff)
    open(path, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
                           chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))
src, dst, X, Y, W, H = sys.argv[1], sys.argv[2], *map(int, sys.argv[3:7])
scale = float(sys.argv[7]) if len(sys.argv) > 7 else 1.0
w, h, ch, rows = read_png(src)
def px(x, y, c):
    x = min(max(x, 0), w - 1); y = min(max(y, 0), h - 1); return rows[y][x * ch + c]
out = []
for y in range(Y, Y + H):
    line = bytearray()
    for x in range(X, X + W):
        # the output pixel's centre in the source (bilinear, texel centres at +0.5)
        sx = (x + 0.5) / scale - 0.5; sy = (y + 0.5) / scale - 0.5
        x0, y0 = int(sx // 1), int(sy // 1); fx, fy = sx - x0, sy - y0
        for c in range(3):
            v = (px(x0, y0, c) * (1-fx) + px(x0+1, y0, c) * fx) * (1-fy) + (px(x0, y0+1, c) * (1-fx) + px(x0+1, y0+1, c) * fx) * fy
            line.append(int(v + 0.5))
    out.append(line)
write_png(dst, W, H, out)
