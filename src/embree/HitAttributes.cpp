// Compiled once per SIMD target by Highway's foreach_target, and with -ffp-contract=off (see
// CMakeLists.txt): a fused multiply-add would round differently from the peer's scalar path.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "embree/HitAttributes.cpp"
#include "embree/HitAttributes.h"

#include <hwy/foreach_target.h>  // before highway.h
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace deepimage::embree {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using MF = hn::Mask<DF>;

struct V3 {
  VF x, y, z;
};

HWY_INLINE V3 sub(const V3& a, const V3& b) {
  return {hn::Sub(a.x, b.x), hn::Sub(a.y, b.y), hn::Sub(a.z, b.z)};
}

// glm::dot: (x + y) + z of the products.
HWY_INLINE VF dot(const V3& a, const V3& b) {
  return hn::Add(hn::Add(hn::Mul(a.x, b.x), hn::Mul(a.y, b.y)), hn::Mul(a.z, b.z));
}

// glm::cross, term for term.
HWY_INLINE V3 cross(const V3& a, const V3& b) {
  return {hn::Sub(hn::Mul(a.y, b.z), hn::Mul(b.y, a.z)),
          hn::Sub(hn::Mul(a.z, b.x), hn::Mul(b.z, a.x)),
          hn::Sub(hn::Mul(a.x, b.y), hn::Mul(b.x, a.y))};
}

// w0 * a + w1 * b + w2 * c, left to right: glm's vector sum of scaled corners.
HWY_INLINE VF lerp3(VF w0, VF w1, VF w2, VF a, VF b, VF c) {
  return hn::Add(hn::Add(hn::Mul(w0, a), hn::Mul(w1, b)), hn::Mul(w2, c));
}

void InterpolateHits(const HitLanes& in, const HitNeeds& needs, raster::HitShadeInput& out) {
  const DF df;
  const DI di;
  const int lanes = int(hn::Lanes(df));
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  out.n = in.n;
  for (int k = 0; k < in.n; k += lanes) {
    const MF live = hn::FirstN(df, size_t(in.n - k));
    auto load = [&](const float* a) { return hn::Load(df, a + k); };
    auto flag = [&](const int32_t* a) {
      return hn::And(live, hn::RebindMask(df, hn::Ne(hn::Load(di, a + k), hn::Zero(di))));
    };
    auto store = [&](MF keep, VF x, float* to) {
      hn::Store(hn::IfThenElseZero(keep, x), df, to + k);
    };
    auto corner = [&](int i) {
      return V3{load(in.p[3 * i]), load(in.p[3 * i + 1]), load(in.p[3 * i + 2])};
    };
    // The peer's l = (1 - u - v, u, v).
    const VF l1 = load(in.bu), l2 = load(in.bv);
    const VF l0 = hn::Sub(hn::Sub(one, l1), l2);

    if (needs.uv) {
      const MF hasUv = flag(in.hasUv);
      const VF au = load(in.uv[0]), av = load(in.uv[1]), bu = load(in.uv[2]), bv = load(in.uv[3]),
               cu = load(in.uv[4]), cv = load(in.uv[5]);
      const VF u = lerp3(l0, l1, l2, au, bu, cu), v = lerp3(l0, l1, l2, av, bv, cv);
      store(hasUv, u, out.u);
      store(hasUv, v, out.v);
      if (needs.derivatives) {
        const V3 p0 = corner(0);
        const V3 e1 = sub(corner(1), p0), e2 = sub(corner(2), p0);
        // planeBarycentrics of the neighbouring pixel's ray, then uv there minus uv; zero
        // where the ray runs along the plane (det == 0) or the mesh has no uvs.
        auto derivative = [&](const float(*ray)[HitLanes::kCapacity], float* du, float* dv) {
          const V3 o{load(ray[0]), load(ray[1]), load(ray[2])};
          const V3 d{load(ray[3]), load(ray[4]), load(ray[5])};
          const V3 pv = cross(d, e2);
          const VF det = dot(e1, pv);
          const VF inv = hn::Div(one, det);
          const V3 tv = sub(o, p0);
          const V3 qv = cross(tv, e1);
          const VF bx = hn::Mul(dot(tv, pv), inv), by = hn::Mul(dot(d, qv), inv);
          const VF w = hn::Sub(hn::Sub(one, bx), by);
          const MF keep = hn::And(hasUv, hn::Ne(det, zero));
          store(keep, hn::Sub(lerp3(w, bx, by, au, bu, cu), u), du);
          store(keep, hn::Sub(lerp3(w, bx, by, av, bv, cv), v), dv);
        };
        derivative(in.right, out.dudx, out.dvdx);
        derivative(in.down, out.dudy, out.dvdy);
      }
    }

    if (needs.normals) {
      const MF smooth = flag(in.hasNormals);
      // Smooth: normalMatrix * (l0 n0 + l1 n1 + l2 n2), glm's column-major product.
      VF s[3];
      for (int c = 0; c < 3; ++c)
        s[c] =
            lerp3(l0, l1, l2, load(in.normal[c]), load(in.normal[3 + c]), load(in.normal[6 + c]));
      VF nSmooth[3];
      for (int r = 0; r < 3; ++r) {
        const VF m0 = in.oneMatrix ? hn::Set(df, in.matrix[r]) : load(in.m[r]);
        const VF m1 = in.oneMatrix ? hn::Set(df, in.matrix[3 + r]) : load(in.m[3 + r]);
        const VF m2 = in.oneMatrix ? hn::Set(df, in.matrix[6 + r]) : load(in.m[6 + r]);
        nSmooth[r] = hn::Add(hn::Add(hn::Mul(m0, s[0]), hn::Mul(m1, s[1])), hn::Mul(m2, s[2]));
      }
      // Flat: cross(p1 - p0, p2 - p0).
      const V3 p0 = corner(0);
      const V3 flat = cross(sub(corner(1), p0), sub(corner(2), p0));
      store(live, hn::IfThenElse(smooth, nSmooth[0], flat.x), out.nx);
      store(live, hn::IfThenElse(smooth, nSmooth[1], flat.y), out.ny);
      store(live, hn::IfThenElse(smooth, nSmooth[2], flat.z), out.nz);
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace deepimage::embree
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace deepimage::embree {

HWY_EXPORT(InterpolateHits);

void interpolateHits(const HitLanes& in, const HitNeeds& needs, raster::HitShadeInput& out) {
  HWY_DYNAMIC_DISPATCH(InterpolateHits)(in, needs, out);
}

}  // namespace deepimage::embree
#endif
