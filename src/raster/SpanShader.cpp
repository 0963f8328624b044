// Compiled once per SIMD target by Highway's foreach_target, and with -ffp-contract=off (see
// CMakeLists.txt): a fused multiply-add would round differently from the scalar path.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/SpanShader.cpp"
#include "raster/SpanShader.h"

#include <hwy/foreach_target.h>  // before highway.h
#include <hwy/highway.h>

#include "deepimage/Srgb.h"
#include "io/SrgbEncodeFast.h"
#include "raster/MipLog2.h"

HWY_BEFORE_NAMESPACE();
namespace deepimage::raster {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;

// (a0 * b0 + a1 * b1) + a2 * b2: glm::dot's order.
HWY_INLINE VF dot3(VF a0, VF a1, VF a2, const float* b) {
  const DF df;
  return hn::Add(hn::Add(hn::Mul(a0, hn::Set(df, b[0])), hn::Mul(a1, hn::Set(df, b[1]))),
                 hn::Mul(a2, hn::Set(df, b[2])));
}

// uint32_t(glm::clamp(x, 0, 1) * 255 + 0.5), with glm's comparisons so a NaN stays a NaN until
// the conversion, which the scalar path (a 64-bit truncation, then the low half) turns into 0.
HWY_INLINE hn::Vec<DI> quantize(VF x) {
  const DF df;
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
  x = hn::IfThenElse(hn::Lt(x, zero), zero, x);
  x = hn::IfThenElse(hn::Lt(one, x), one, x);
  x = hn::Add(hn::Mul(x, hn::Set(df, 255.0f)), hn::Set(df, 0.5f));
  return hn::ConvertTo(DI(), hn::IfThenElseZero(hn::Eq(x, x), x));
}

// packRgba8: four codes as they are.
HWY_INLINE void pack(VF r, VF g, VF b, VF a, uint32_t* out) {
  const DI di;
  const auto packed =
      hn::Or(hn::Or(quantize(r), hn::ShiftLeft<8>(quantize(g))),
             hn::Or(hn::ShiftLeft<16>(quantize(b)), hn::ShiftLeft<24>(quantize(a))));
  hn::StoreU(packed, di, reinterpret_cast<int32_t*>(out));
}

// encodeSrgb8Fast a vector at a time (SrgbEncodeFast.h): the code of x's 16-bit bucket (a byte,
// gathered as a word at its offset), plus one where x reaches the next threshold; 255 from 1.0
// up, 0 for zero, negatives and NaN. The same count of thresholds as encodeSrgb8.
HWY_INLINE hn::Vec<DI> encodeSrgb(VF x, const detail::SrgbBuckets& buckets) {
  const DF df;
  const DI di;
  const auto inside =
      hn::RebindMask(di, hn::And(hn::Lt(hn::Zero(df), x), hn::Lt(x, hn::Set(df, 1.0f))));
  const auto bucket = hn::IfThenElseZero(inside, hn::ShiftRight<16>(hn::BitCast(di, x)));
  const auto lowest =
      hn::And(hn::GatherOffset(di, reinterpret_cast<const int32_t*>(buckets.lowest), bucket),
              hn::Set(di, 0xff));
  const VF above = hn::GatherIndex(df, buckets.threshold, hn::Add(lowest, hn::Set(di, 1)));
  const auto code =
      hn::Add(lowest, hn::IfThenElseZero(hn::RebindMask(di, hn::Ge(x, above)), hn::Set(di, 1)));
  const auto top = hn::RebindMask(di, hn::Ge(x, hn::Set(df, 1.0f)));
  return hn::IfThenElse(top, hn::Set(di, 255), hn::IfThenElseZero(inside, code));
}

// packSrgb8Alpha8: RGB encoded, alpha as a code.
HWY_INLINE void packSrgb(VF r, VF g, VF b, VF a, const detail::SrgbBuckets& buckets,
                         uint32_t* out) {
  const DI di;
  const auto packed =
      hn::Or(hn::Or(encodeSrgb(r, buckets), hn::ShiftLeft<8>(encodeSrgb(g, buckets))),
             hn::Or(hn::ShiftLeft<16>(encodeSrgb(b, buckets)), hn::ShiftLeft<24>(quantize(a))));
  hn::StoreU(packed, di, reinterpret_cast<int32_t*>(out));
}

// FragmentShader's safeNormalize: n / |n|, or +z for a zero (or NaN) length.
HWY_INLINE void normalize(VF& x, VF& y, VF& z) {
  const DF df;
  const VF len2 = hn::Add(hn::Add(hn::Mul(x, x), hn::Mul(y, y)), hn::Mul(z, z));
  const VF inv = hn::Div(hn::Set(df, 1.0f), hn::Sqrt(len2));
  const auto positive = hn::Lt(hn::Zero(df), len2);
  x = hn::IfThenElseZero(positive, hn::Mul(x, inv));
  y = hn::IfThenElseZero(positive, hn::Mul(y, inv));
  z = hn::IfThenElse(positive, hn::Mul(z, inv), hn::Set(df, 1.0f));
}

// Texture.cpp's floorToInt: truncate, then step down where that rounded up.
HWY_INLINE hn::Vec<DI> floorToInt(VF x) {
  const DF df;
  const DI di;
  const auto i = hn::ConvertTo(di, x);
  return hn::Sub(
      i, hn::IfThenElseZero(hn::RebindMask(di, hn::Gt(hn::ConvertTo(df, i), x)), hn::Set(di, 1)));
}

// Texture.cpp's fract: 0 beyond 2^23 (and for NaN and infinities).
HWY_INLINE VF fract(VF x) {
  const DF df;
  const auto small = hn::Lt(hn::Abs(x), hn::Set(df, 8388608.0f));
  return hn::IfThenElseZero(small, hn::Sub(x, hn::ConvertTo(df, floorToInt(x))));
}

// MipLog2.h's mipLog2, operation for operation.
HWY_INLINE VF mipLog2(VF x) {
  namespace k = mip_log2;
  const DF df;
  const DI di;
  const auto bits = hn::BitCast(di, x);
  const auto mantissa = hn::And(bits, hn::Set(di, 0x7fffff));
  const auto up =
      hn::IfThenElseZero(hn::Gt(mantissa, hn::Set(di, int32_t(k::kSqrt2Mantissa))), hn::Set(di, 1));
  const auto e =
      hn::Add(hn::Sub(hn::And(hn::ShiftRight<23>(bits), hn::Set(di, 0xff)), hn::Set(di, 127)), up);
  const VF m = hn::BitCast(df, hn::Or(mantissa, hn::ShiftLeft<23>(hn::Sub(hn::Set(di, 127), up))));
  const VF one = hn::Set(df, 1.0f);
  const VF s = hn::Div(hn::Sub(m, one), hn::Add(m, one));
  const VF s2 = hn::Mul(s, s);
  VF p = hn::Add(hn::Mul(hn::Set(df, k::kC9), s2), hn::Set(df, k::kC7));
  p = hn::Add(hn::Mul(p, s2), hn::Set(df, k::kC5));
  p = hn::Add(hn::Mul(p, s2), hn::Set(df, k::kC3));
  p = hn::Add(hn::Mul(p, s2), hn::Set(df, k::kC1));
  return hn::Add(hn::ConvertTo(df, e), hn::Mul(hn::Mul(s, p), hn::Set(df, k::kInvLn2)));
}

// Texture::sampleLevel for each lane's level: texels decoded to linear (kSrgbDecode gathers
// and alpha / 255), then bilinear with GL_REPEAT.
HWY_INLINE void sampleLevel(const SpanTexture& tex, hn::Vec<DI> level, VF u, VF v, VF out[4]) {
  const DF df;
  const DI di;
  // Neighbouring fragments mostly share a level: then its size and offset are set, not gathered.
  hn::Vec<DI> width, height, offset;
  const int32_t first = hn::GetLane(level);
  if (hn::AllTrue(di, hn::Eq(level, hn::Set(di, first)))) {
    width = hn::Set(di, tex.levelWidth[first]);
    height = hn::Set(di, tex.levelHeight[first]);
    offset = hn::Set(di, tex.levelOffset[first]);
  } else {
    width = hn::GatherIndex(di, tex.levelWidth, level);
    height = hn::GatherIndex(di, tex.levelHeight, level);
    offset = hn::GatherIndex(di, tex.levelOffset, level);
  }
  const VF half = hn::Set(df, 0.5f), one = hn::Set(df, 1.0f);
  const VF x = hn::Sub(hn::Mul(fract(u), hn::ConvertTo(df, width)), half);
  const VF y = hn::Sub(hn::Mul(fract(hn::Sub(one, v)), hn::ConvertTo(df, height)), half);
  // Texture.cpp's wrapPair.
  auto wrap = [&](VF t, hn::Vec<DI> size, hn::Vec<DI>& i0, hn::Vec<DI>& i1, VF& frac) {
    auto i = floorToInt(t);
    frac = hn::Sub(t, hn::ConvertTo(df, i));
    i = hn::IfThenElse(hn::Lt(i, hn::Zero(di)), hn::Add(i, size), i);
    i = hn::IfThenElse(hn::Lt(i, size), i, hn::Sub(i, size));
    i0 = i;
    const auto next = hn::Add(i, hn::Set(di, 1));
    i1 = hn::IfThenZeroElse(hn::Eq(next, size), next);
  };
  hn::Vec<DI> x0, x1, y0, y1;
  VF fx, fy;
  wrap(x, width, x0, x1, fx);
  wrap(y, height, y0, y1, fy);
  const VF w00 = hn::Mul(hn::Sub(one, fx), hn::Sub(one, fy));
  const VF w10 = hn::Mul(fx, hn::Sub(one, fy));
  const VF w01 = hn::Mul(hn::Sub(one, fx), fy);
  const VF w11 = hn::Mul(fx, fy);
  const auto row0 = hn::Add(offset, hn::Mul(y0, width));
  const auto row1 = hn::Add(offset, hn::Mul(y1, width));
  const int32_t* texels = reinterpret_cast<const int32_t*>(tex.texels);
  const auto t00 = hn::GatherIndex(di, texels, hn::Add(row0, x0));
  const auto t10 = hn::GatherIndex(di, texels, hn::Add(row0, x1));
  const auto t01 = hn::GatherIndex(di, texels, hn::Add(row1, x0));
  const auto t11 = hn::GatherIndex(di, texels, hn::Add(row1, x1));
  const auto byte = hn::Set(di, 0xff);
  auto channel = [&](hn::Vec<DI> texel, int c) {
    const auto code = hn::And(hn::ShiftRightSame(texel, 8 * c), byte);
    if (c < 3) return hn::GatherIndex(df, kSrgbDecode, code);
    return hn::Mul(hn::ConvertTo(df, code), hn::Set(df, 1.0f / 255.0f));
  };
  for (int c = 0; c < 4; ++c) {
    VF acc = hn::Mul(channel(t00, c), w00);
    acc = hn::Add(acc, hn::Mul(channel(t10, c), w10));
    acc = hn::Add(acc, hn::Mul(channel(t01, c), w01));
    out[c] = hn::Add(acc, hn::Mul(channel(t11, c), w11));
  }
}

// Texture::sample: trilinear between the two levels around lod.
HWY_INLINE void sample(const SpanTexture& tex, VF u, VF v, VF lod, VF out[4]) {
  const DF df;
  const DI di;
  const VF maxLod = hn::Set(df, float(tex.levels - 1));
  lod = hn::IfThenElseZero(hn::Eq(lod, lod), lod);
  // std::clamp(lod, 0, maxLod)
  lod = hn::IfThenElse(hn::Lt(lod, hn::Zero(df)), hn::Zero(df),
                       hn::IfThenElse(hn::Lt(maxLod, lod), maxLod, lod));
  const auto l0 = hn::ConvertTo(di, lod);
  const VF t = hn::Sub(lod, hn::ConvertTo(df, l0));
  sampleLevel(tex, l0, u, v, out);
  const auto l1 = hn::Add(l0, hn::Set(di, 1));
  const auto blend =
      hn::And(hn::Gt(t, hn::Zero(df)), hn::RebindMask(df, hn::Lt(l1, hn::Set(di, tex.levels))));
  if (hn::AllFalse(df, blend)) return;
  VF next[4];
  sampleLevel(tex, hn::Min(l1, hn::Set(di, tex.levels - 1)), u, v, next);
  for (int c = 0; c < 4; ++c)
    out[c] = hn::IfThenElse(blend, hn::Add(out[c], hn::Mul(hn::Sub(next[c], out[c]), t)), out[c]);
}

// FragmentShader::lod, then sample().
HWY_INLINE void texture(const SpanTexture& tex, VF u, VF v, VF dudx, VF dvdx, VF dudy, VF dvdy,
                        VF out[4]) {
  const DF df;
  const VF sx = hn::Set(df, tex.texelsPerUv[0]), sy = hn::Set(df, tex.texelsPerUv[1]);
  const VF xu = hn::Mul(dudx, sx), xv = hn::Mul(dvdx, sy);
  const VF yu = hn::Mul(dudy, sx), yv = hn::Mul(dvdy, sy);
  const VF a = hn::Add(hn::Mul(xu, xu), hn::Mul(xv, xv));
  const VF b = hn::Add(hn::Mul(yu, yu), hn::Mul(yv, yv));
  const VF rho2 = hn::IfThenElse(hn::Lt(a, b), b, a);  // std::max(a, b)
  const auto positive = hn::Lt(hn::Zero(df), rho2);
  const VF lod = hn::IfThenElseZero(positive, hn::Mul(hn::Set(df, 0.5f), mipLog2(rho2)));
  sample(tex, u, v, lod, out);
}

// Edge i's exact values at fragments k0 .. k0 + lanes - 1 of in, moved (right, down) pixels,
// rounded to float as the scalar path rounds them.
HWY_INLINE VF edgeAt(const SpanTriangle& t, const SpanInput& in, int i, int k0, int right,
                     int down) {
  const int64_t base = t.origin[i] + right * t.stepX[i] + down * t.stepY[i];
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  if constexpr (HWY_LANES(float) == 16) {
    // Sixteen int64 values in two halves, each converted to eight floats in one instruction.
    const __m512i dx = _mm512_load_si512(in.dx + k0), dy = _mm512_load_si512(in.dy + k0);
    const __m512i sx = _mm512_set1_epi64(t.stepX[i]), sy = _mm512_set1_epi64(t.stepY[i]);
    const __m512i b = _mm512_set1_epi64(base);
    auto half = [&](__m256i x, __m256i y) {
      const __m512i v =
          _mm512_add_epi64(b, _mm512_add_epi64(_mm512_mullo_epi64(_mm512_cvtepi32_epi64(x), sx),
                                               _mm512_mullo_epi64(_mm512_cvtepi32_epi64(y), sy)));
      return _mm512_cvtepi64_ps(v);
    };
    const __m256 lo = half(_mm512_castsi512_si256(dx), _mm512_castsi512_si256(dy));
    const __m256 hi = half(_mm512_extracti64x4_epi64(dx, 1), _mm512_extracti64x4_epi64(dy, 1));
    return VF{_mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1)};
  }
#endif
  const DF df;
  HWY_ALIGN float values[HWY_MAX_BYTES / sizeof(float)];
  for (size_t j = 0; j < hn::Lanes(df); ++j)
    values[j] =
        float(base + int64_t(in.dx[k0 + j]) * t.stepX[i] + int64_t(in.dy[k0 + j]) * t.stepY[i]);
  return hn::Load(df, values);
}

// FragmentShader::shade for a vector of fragments from their interpolated uv and normal: what
// ShadeSpan and ShadeHits share, the same operations in the same order. derivatives(dudx,
// dvdx, dudy, dvdy) is called only for a textured material (the mip level's uv footprint).
template <class Derivatives>
HWY_INLINE void shadeLanes(const SpanShading& s, VF u, VF v, VF nx, VF ny, VF nz,
                           const detail::SrgbBuckets& buckets, const Derivatives& derivatives,
                           uint32_t* rgbaOut) {
  const DF df;
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  if (s.mode == SpanMode::Uv) {
    pack(hn::Sub(u, hn::Floor(u)), hn::Sub(v, hn::Floor(v)), zero, one, rgbaOut);
    return;
  }
  if (s.mode == SpanMode::Normal) {
    normalize(nx, ny, nz);
    const VF half = hn::Set(df, 0.5f);
    pack(hn::Add(hn::Mul(nx, half), half), hn::Add(hn::Mul(ny, half), half),
         hn::Add(hn::Mul(nz, half), half), one, rgbaOut);
    return;
  }
  VF factor[3] = {one, one, one};
  if (s.mode == SpanMode::Lit) {
    normalize(nx, ny, nz);
    const VF diffuse = hn::Abs(dot3(nx, ny, nz, s.toLight));
    for (int c = 0; c < 3; ++c)
      factor[c] = hn::Add(hn::Set(df, s.ambient[c]), hn::Mul(hn::Set(df, s.light[c]), diffuse));
  }
  VF texel[4] = {one, one, one, one};
  if (s.textured) {
    VF dudx, dvdx, dudy, dvdy;
    derivatives(dudx, dvdx, dudy, dvdy);
    texture(s.texture, u, v, dudx, dvdx, dudy, dvdy, texel);
  }
  // Colour x texel, then x the lighting factor.
  VF rgba[4];
  for (int c = 0; c < 4; ++c) {
    rgba[c] = hn::Set(df, s.color[c]);
    if (s.textured) rgba[c] = hn::Mul(rgba[c], texel[c]);
    if (c < 3 && s.mode == SpanMode::Lit) rgba[c] = hn::Mul(rgba[c], factor[c]);
  }
  packSrgb(rgba[0], rgba[1], rgba[2], rgba[3], buckets, rgbaOut);
}

void ShadeSpan(const SpanTriangle& t, const SpanShading& s, const SpanInput& in, SpanResult& out) {
  const DF df;
  const int lanes = int(hn::Lanes(df));
  const int n = in.n;
  const detail::SrgbBuckets& buckets = detail::srgbBuckets();
  // 1 / perspective and the interpolation of per-vertex a0..a2 (a / w already) at b.
  auto at = [&](VF b0, VF b1, VF b2, const float* aW, VF invPerspective) {
    return hn::Mul(dot3(b0, b1, b2, aW), invPerspective);
  };
  for (int k = 0; k < n; k += lanes) {
    const VF b0 = edgeAt(t, in, 0, k, 0, 0), b1 = edgeAt(t, in, 1, k, 0, 0),
             b2 = edgeAt(t, in, 2, k, 0, 0);
    const VF perspective = dot3(b0, b1, b2, t.invW);
    hn::StoreU(hn::Div(dot3(b0, b1, b2, t.depthW), perspective), df, out.depth + k);
    if (s.mode == SpanMode::Constant) {
      hn::StoreU(hn::Set(DI(), int32_t(s.constantRgba)), DI(),
                 reinterpret_cast<int32_t*>(out.rgba + k));
      continue;
    }
    const VF sInv = hn::Div(hn::Set(df, 1.0f), perspective);
    // Perspective-correct barycentrics: (b * invW) * s.
    const VF l0 = hn::Mul(hn::Mul(b0, hn::Set(df, t.invW[0])), sInv);
    const VF l1 = hn::Mul(hn::Mul(b1, hn::Set(df, t.invW[1])), sInv);
    const VF l2 = hn::Mul(hn::Mul(b2, hn::Set(df, t.invW[2])), sInv);
    const VF u = dot3(l0, l1, l2, t.u), v = dot3(l0, l1, l2, t.v);
    const VF nx = dot3(l0, l1, l2, t.nx), ny = dot3(l0, l1, l2, t.ny), nz = dot3(l0, l1, l2, t.nz);
    // uv one pixel right and one down, minus uv: the derivatives for the mip level.
    auto derivatives = [&](VF& dudx, VF& dvdx, VF& dudy, VF& dvdy) {
      const VF one = hn::Set(df, 1.0f);
      const VF x0 = edgeAt(t, in, 0, k, 1, 0), x1 = edgeAt(t, in, 1, k, 1, 0),
               x2 = edgeAt(t, in, 2, k, 1, 0);
      const VF xInv = hn::Div(one, dot3(x0, x1, x2, t.invW));
      const VF y0 = edgeAt(t, in, 0, k, 0, 1), y1 = edgeAt(t, in, 1, k, 0, 1),
               y2 = edgeAt(t, in, 2, k, 0, 1);
      const VF yInv = hn::Div(one, dot3(y0, y1, y2, t.invW));
      dudx = hn::Sub(at(x0, x1, x2, t.uW, xInv), u);
      dvdx = hn::Sub(at(x0, x1, x2, t.vW, xInv), v);
      dudy = hn::Sub(at(y0, y1, y2, t.uW, yInv), u);
      dvdy = hn::Sub(at(y0, y1, y2, t.vW, yInv), v);
    };
    shadeLanes(s, u, v, nx, ny, nz, buckets, derivatives, out.rgba + k);
  }
}

// ShadeSpan's shading of a fragment from its interpolated attributes, for hits of any
// triangles (HitShadeInput): the same operations in the same order.
void ShadeHits(const SpanShading& s, const HitShadeInput& in, uint32_t* rgbaOut) {
  const DF df;
  const DI di;
  const int lanes = int(hn::Lanes(df));
  const detail::SrgbBuckets& buckets = detail::srgbBuckets();
  for (int k = 0; k < in.n; k += lanes) {
    if (s.mode == SpanMode::Constant) {
      hn::StoreU(hn::Set(di, int32_t(s.constantRgba)), di, reinterpret_cast<int32_t*>(rgbaOut + k));
      continue;
    }
    auto derivatives = [&](VF& dudx, VF& dvdx, VF& dudy, VF& dvdy) {
      dudx = hn::Load(df, in.dudx + k), dvdx = hn::Load(df, in.dvdx + k);
      dudy = hn::Load(df, in.dudy + k), dvdy = hn::Load(df, in.dvdy + k);
    };
    shadeLanes(s, hn::Load(df, in.u + k), hn::Load(df, in.v + k), hn::Load(df, in.nx + k),
               hn::Load(df, in.ny + k), hn::Load(df, in.nz + k), buckets, derivatives, rgbaOut + k);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace deepimage::raster
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace deepimage::raster {

HWY_EXPORT(ShadeSpan);

void shadeSpan(const SpanTriangle& t, const SpanShading& shading, const SpanInput& in,
               SpanResult& out) {
  HWY_DYNAMIC_DISPATCH(ShadeSpan)(t, shading, in, out);
}

HWY_EXPORT(ShadeHits);

void shadeHits(const SpanShading& shading, const HitShadeInput& in, uint32_t* rgba) {
  HWY_DYNAMIC_DISPATCH(ShadeHits)(shading, in, rgba);
}

}  // namespace deepimage::raster
#endif
