# Independent SSIM reference for tests/ImageCompareTest.cpp (run once: prints 0.956927210889).
# Full 2-D window and explicit sums, unlike the separable C++ code; needs numpy.
import numpy as np
W, H = 40, 32
y, x = np.mgrid[0:H, 0:W].astype(np.float64)
img = 0.5 + 0.4 * np.sin(0.7 * x + 0.3 * y) * np.cos(0.45 * y)
img = np.where(x >= 20, np.minimum(img + 0.1, 1.0), img)
img = img.astype(np.float32).astype(np.float64)  # the test holds float pixels
p = np.pad(img, 1, mode='edge')
blur = sum(p[1 + dy:1 + dy + H, 1 + dx:1 + dx + W] for dy in (-1, 0, 1) for dx in (-1, 0, 1)) / 9.0
blur = blur.astype(np.float32).astype(np.float64)
g = np.exp(-((np.arange(11) - 5.0) ** 2) / (2 * 1.5 ** 2))
win = np.outer(g, g); win /= win.sum()
C1, C2 = 0.01 ** 2, 0.03 ** 2
vals = []
for j in range(H - 10):
    for i in range(W - 10):
        a = img[j:j + 11, i:i + 11]; b = blur[j:j + 11, i:i + 11]
        ma = (win * a).sum(); mb = (win * b).sum()
        va = (win * (a - ma) ** 2).sum(); vb = (win * (b - mb) ** 2).sum()
        cab = (win * (a - ma) * (b - mb)).sum()
        vals.append((2 * ma * mb + C1) * (2 * cab + C2) / ((ma * ma + mb * mb + C1) * (va + vb + C2)))
print("%.12f" % np.mean(vals))
