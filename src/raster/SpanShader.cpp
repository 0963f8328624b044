// Compiled once per SIMD target by Highway's foreach_target, and with -ffp-contract=off (see
// CMakeLists.txt): a fused multiply-add would round differently from the scalar path.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/SpanShader.cpp"
#include "raster/SpanShader.h"

#include <hwy/foreach_target.h>  // before highway.h
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace deepimage::raster {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Lanes of double (the exact edge values) and as many of float (everything after).
using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;
using DI = hn::RebindToSigned<DF>;
using VD = hn::Vec<DD>;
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

HWY_INLINE void pack(VF r, VF g, VF b, VF a, uint32_t* out) {
  const DI di;
  const auto packed =
      hn::Or(hn::Or(quantize(r), hn::ShiftLeft<8>(quantize(g))),
             hn::Or(hn::ShiftLeft<16>(quantize(b)), hn::ShiftLeft<24>(quantize(a))));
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

void ShadeSpan(const SpanTriangle& t, const SpanShading& s, const double edge[3],
               const double stepX[3], const double stepY[3], int n, SpanResult& out) {
  const DD dd;
  const DF df;
  const int lanes = int(hn::Lanes(dd));
  // Edge i at fragments k, offset by `plus`: exact in double, then rounded once to float,
  // as float(int64_t) rounds in the scalar path.
  auto edgeAt = [&](int i, VD k, double plus) {
    return hn::DemoteTo(df,
                        hn::Add(hn::Set(dd, edge[i] + plus), hn::Mul(k, hn::Set(dd, stepX[i]))));
  };
  // 1 / perspective and the interpolation of per-vertex a0..a2 (a / w already) at b.
  auto at = [&](VF b0, VF b1, VF b2, const float* aW, VF invPerspective) {
    return hn::Mul(dot3(b0, b1, b2, aW), invPerspective);
  };
  for (int k0 = 0; k0 < n; k0 += lanes) {
    const VD k = hn::Add(hn::Iota(dd, 0.0), hn::Set(dd, double(k0)));
    const VF b0 = edgeAt(0, k, 0.0), b1 = edgeAt(1, k, 0.0), b2 = edgeAt(2, k, 0.0);
    const VF perspective = dot3(b0, b1, b2, t.invW);
    hn::StoreU(hn::Div(dot3(b0, b1, b2, t.depthW), perspective), df, out.depth + k0);
    const VF sInv = hn::Div(hn::Set(df, 1.0f), perspective);
    // Perspective-correct barycentrics: (b * invW) * s.
    const VF l0 = hn::Mul(hn::Mul(b0, hn::Set(df, t.invW[0])), sInv);
    const VF l1 = hn::Mul(hn::Mul(b1, hn::Set(df, t.invW[1])), sInv);
    const VF l2 = hn::Mul(hn::Mul(b2, hn::Set(df, t.invW[2])), sInv);
    const VF u = dot3(l0, l1, l2, t.u), v = dot3(l0, l1, l2, t.v);
    VF nx = dot3(l0, l1, l2, t.nx), ny = dot3(l0, l1, l2, t.ny), nz = dot3(l0, l1, l2, t.nz);

    const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
    if (s.mode == SpanMode::Uv) {
      pack(hn::Sub(u, hn::Floor(u)), hn::Sub(v, hn::Floor(v)), zero, one, out.rgba + k0);
      continue;
    }
    if (s.mode == SpanMode::Normal) {
      normalize(nx, ny, nz);
      const VF half = hn::Set(df, 0.5f);
      pack(hn::Add(hn::Mul(nx, half), half), hn::Add(hn::Mul(ny, half), half),
           hn::Add(hn::Mul(nz, half), half), one, out.rgba + k0);
      continue;
    }
    VF factor[3] = {one, one, one};
    if (s.mode == SpanMode::Lit) {
      normalize(nx, ny, nz);
      const VF diffuse = hn::Abs(dot3(nx, ny, nz, s.toLight));
      for (int c = 0; c < 3; ++c)
        factor[c] = hn::Add(hn::Set(df, s.ambient[c]), hn::Mul(hn::Set(df, s.light[c]), diffuse));
    }
    if (s.textured) {
      hn::StoreU(u, df, out.u + k0);
      hn::StoreU(v, df, out.v + k0);
      // uv one pixel right and one down, minus uv: the derivatives for the mip level.
      const VF x0 = edgeAt(0, k, stepX[0]), x1 = edgeAt(1, k, stepX[1]),
               x2 = edgeAt(2, k, stepX[2]);
      const VF xInv = hn::Div(one, dot3(x0, x1, x2, t.invW));
      hn::StoreU(hn::Sub(at(x0, x1, x2, t.uW, xInv), u), df, out.dudx + k0);
      hn::StoreU(hn::Sub(at(x0, x1, x2, t.vW, xInv), v), df, out.dvdx + k0);
      const VF y0 = edgeAt(0, k, stepY[0]), y1 = edgeAt(1, k, stepY[1]),
               y2 = edgeAt(2, k, stepY[2]);
      const VF yInv = hn::Div(one, dot3(y0, y1, y2, t.invW));
      hn::StoreU(hn::Sub(at(y0, y1, y2, t.uW, yInv), u), df, out.dudy + k0);
      hn::StoreU(hn::Sub(at(y0, y1, y2, t.vW, yInv), v), df, out.dvdy + k0);
      for (int c = 0; c < 3; ++c) hn::StoreU(factor[c], df, out.factor[c] + k0);
      continue;
    }
    VF rgb[3];
    for (int c = 0; c < 3; ++c) {
      rgb[c] = hn::Set(df, s.color[c]);
      if (s.mode == SpanMode::Lit) rgb[c] = hn::Mul(rgb[c], factor[c]);
    }
    pack(rgb[0], rgb[1], rgb[2], hn::Set(df, s.color[3]), out.rgba + k0);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace deepimage::raster
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace deepimage::raster {

HWY_EXPORT(ShadeSpan);

void shadeSpan(const SpanTriangle& t, const SpanShading& shading, const double edge[3],
               const double stepX[3], const double stepY[3], int n, SpanResult& out) {
  HWY_DYNAMIC_DISPATCH(ShadeSpan)(t, shading, edge, stepX, stepY, n, out);
}

}  // namespace deepimage::raster
#endif
