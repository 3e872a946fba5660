// Area lights: sampling and pdfs. See light.h for the contract; the conventions decided here:
//
// * Failure is `nullopt`. sample() returns nullopt exactly when the density it would report is 0:
//   a triangle seen from behind or edge-on (the plane through it contains the shading point),
//   a degenerate light, or a non-finite density. A returned sample always has 0 < pdf < ∞.
// * Normals come from the light's own geometry. pdf() takes `nOnLight` for symmetry with the
//   interface but does not trust it: a triangle's normal is normalize(cross(p1 − p0, p2 − p0))
//   (bit-for-bit what SurfaceHit::ng is), a sphere's is normalize(p − center). So a caller passing
//   a shading normal flipped towards the viewer cannot switch a back face on, and pdf() evaluates
//   exactly the expression sample() evaluated for the same point.
// * The spherical-triangle and sphere-cone geometry is computed in double from the float inputs:
//   both are differences of nearly equal quantities for small or distant lights.
#include "strata/lights/light.h"

#include <algorithm>
#include <cmath>

#include "strata/sampling/warps.h"

namespace strata {

namespace {

// ---- a minimal double-precision vector, private to this file --------------------------------

struct D3 {
  double x = 0, y = 0, z = 0;
};
D3 toD(const Vec3& v) { return {v.x, v.y, v.z}; }
Vec3 toF(const D3& v) { return {float(v.x), float(v.y), float(v.z)}; }
D3 operator+(const D3& a, const D3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 operator-(const D3& a, const D3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 operator-(const D3& a) { return {-a.x, -a.y, -a.z}; }
D3 operator*(double s, const D3& a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(const D3& a, const D3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(const D3& a, const D3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double length(const D3& a) { return std::sqrt(dot(a, a)); }
D3 normalize(const D3& a) { return (1.0 / length(a)) * a; }
double safeSqrt(double x) { return std::sqrt(std::max(0.0, x)); }

// The angle between two unit vectors, accurate near 0 and π (pbrt-v4's AngleBetween).
double angleBetween(const D3& a, const D3& b) {
  if (dot(a, b) < 0) return M_PI - 2 * std::asin(std::min(1.0, length(a + b) / 2));
  return 2 * std::asin(std::min(1.0, length(b - a) / 2));
}

// ---- shared by sample() and pdf() so that the two evaluate identical expressions --------------

Vec3 triangleNormal(const Light& l) { return normalize(cross(l.p1 - l.p0, l.p2 - l.p0)); }

// Solid-angle density at `ref` of uniform area sampling, for the point p with unit normal n:
// pdf_ω = d² / (A · cos θ_light), cos θ_light = dot(n, −wi). One-sided: 0 unless cos θ_light > 0.
// Two-sided (the inside of a sphere) uses |cos θ_light|. 0 when the density is not finite.
float areaPdfToSolidAngle(const Vec3& ref, const Vec3& p, const Vec3& n, float area,
                          bool oneSided) {
  const Vec3 d = p - ref;
  const float dist2 = dot(d, d);
  if (!(dist2 > 0) || !(area > 0)) return 0;
  float cosLight = -dot(n, d) / std::sqrt(dist2);
  if (!oneSided) cosLight = std::fabs(cosLight);
  if (!(cosLight > 0)) return 0;
  const float pdf = dist2 / (area * cosLight);
  return std::isfinite(pdf) ? pdf : 0.0f;
}

// Whether `ref` is on the emitting side of the triangle's plane (strictly).
bool inFrontOfTriangle(const Light& l, const Vec3& ref) {
  const D3 p0 = toD(l.p0);
  const D3 ng = cross(toD(l.p1) - p0, toD(l.p2) - p0);
  return dot(ng, toD(ref) - p0) > 0;
}

// Solid angle the triangle subtends at `ref` (Van Oosterom & Strackee 1983):
//   tan(Ω/2) = |R₀·(R₁×R₂)| / (r₀r₁r₂ + (R₀·R₁) r₂ + (R₀·R₂) r₁ + (R₁·R₂) r₀),  Rᵢ = pᵢ − ref.
// The triple product is evaluated as (ref − p₀)·((p₁ − p₀)×(p₂ − p₀)), which involves no
// cancellation between large terms; atan2 keeps Ω correct past π (negative denominator).
double triangleSolidAngle(const Light& l, const Vec3& ref) {
  const D3 o = toD(ref), p0 = toD(l.p0), p1 = toD(l.p1), p2 = toD(l.p2);
  const D3 r0 = p0 - o, r1 = p1 - o, r2 = p2 - o;
  const double triple = std::fabs(dot(o - p0, cross(p1 - p0, p2 - p0)));
  const double l0 = length(r0), l1 = length(r1), l2 = length(r2);
  const double denom = l0 * l1 * l2 + dot(r0, r1) * l2 + dot(r0, r2) * l1 + dot(r1, r2) * l0;
  return 2 * std::atan2(triple, denom);
}

// Below this solid angle (sr) SphericalTriangle mode falls back to Area sampling: the spherical
// triangle's angles and arcs become differences of nearly equal numbers, while for so small a
// light the 1/d² variation Area sampling suffers from is negligible anyway. Close to 2π (the
// shading point almost on the plane, above the interior) every corner angle tends to π and Arvo's
// formula divides by sin α → 0, so that end falls back too.
constexpr double kMinSphericalSolidAngle = 1e-4;
constexpr double kMaxSphericalSolidAngle = 2 * M_PI - 1e-4;

// The decision both sample() and pdf() make for SphericalTriangle mode at `ref`, as a pure
// function of (triangle, ref): the solid angle to sample uniformly, or 0 to use Area sampling.
// Only meaningful when ref is in front of the triangle.
double sphericalSamplingSolidAngle(const Light& l, const Vec3& ref) {
  const double omega = triangleSolidAngle(l, ref);
  if (!std::isfinite(omega) || omega < kMinSphericalSolidAngle || omega > kMaxSphericalSolidAngle)
    return 0;
  return omega;
}

// Arvo (1995): the direction for (u0, u1) uniform over the spherical triangle with unit corners
// a, b, c and solid angle omega. u0 picks the sub-triangle (a, b, c') of area u0·Ω, c' on arc ac;
// u1 picks the point on arc b → c' with the right density. Written as pbrt-v4's
// SampleSphericalTriangle, but with the area from Van Oosterom–Strackee rather than α+β+γ−π.
std::optional<D3> sampleSphericalTriangle(const D3& a, const D3& b, const D3& c, double omega,
                                          Point2 u) {
  const D3 nab = cross(a, b), nca = cross(c, a);
  if (!(dot(nab, nab) > 0) || !(dot(nca, nca) > 0)) return std::nullopt;
  const double alpha = angleBetween(normalize(nab), -normalize(nca));  // the angle at corner a
  const double cosAlpha = std::cos(alpha), sinAlpha = std::sin(alpha);

  const double apPi = M_PI + double(u.x) * omega;  // A' + π, A' the sub-triangle's area
  const double sinPhi = std::sin(apPi) * cosAlpha - std::cos(apPi) * sinAlpha;  // sin(A' + π − α)
  const double cosPhi = std::cos(apPi) * cosAlpha + std::sin(apPi) * sinAlpha;
  const double k1 = cosPhi + cosAlpha;
  const double k2 = sinPhi - sinAlpha * dot(a, b);
  const double cosBp = (k2 + (k2 * cosPhi - k1 * sinPhi) * cosAlpha) /
                       ((k2 * sinPhi + k1 * cosPhi) * sinAlpha);  // cos of arc a → c'
  if (!std::isfinite(cosBp)) return std::nullopt;
  const double cosB = std::clamp(cosBp, -1.0, 1.0);
  const D3 cPerp = c - dot(c, a) * a;
  if (!(dot(cPerp, cPerp) > 0)) return std::nullopt;
  const D3 cp = cosB * a + safeSqrt(1 - cosB * cosB) * normalize(cPerp);

  const double cosTheta = 1 - double(u.y) * (1 - dot(cp, b));
  const D3 cpPerp = cp - dot(cp, b) * b;
  if (!(dot(cpPerp, cpPerp) > 0)) return b;  // c' = b: the arc is a point
  const D3 w = cosTheta * b + safeSqrt(1 - cosTheta * cosTheta) * normalize(cpPerp);
  return normalize(w);
}

// ---- sphere --------------------------------------------------------------------------------

// The cone of directions a sphere subtends at an outside point: its axis and 1 − cos θ_max, the
// latter as sin²θ_max / (1 + cos θ_max), which equals 1 − cos θ_max exactly but has no
// cancellation: for a small, distant light (veach-mis: r = 0.0333 at d ≈ 10, 1 − cos θ_max ≈
// 5.5e-6) it keeps full precision where 1 − sqrt(1 − r²/d²) in float would be off by ~1 %. (Its
// Taylor series is s²/2 + s⁴/8 + …, s = r/d; the closed form needs no switch-over point.)
struct SphereCone {
  bool outside;
  double dist2;         // |center − ref|²
  double sin2ThetaMax;  // r² / d²
  double oneMinusCos;   // 1 − cos θ_max
};

SphereCone sphereCone(const Light& l, const Vec3& ref) {
  SphereCone c;
  const D3 d = toD(l.center) - toD(ref);
  c.dist2 = dot(d, d);
  const double r2 = double(l.radius) * double(l.radius);
  c.outside = c.dist2 > r2;
  c.sin2ThetaMax = c.outside ? r2 / c.dist2 : 1.0;
  c.oneMinusCos = c.sin2ThetaMax / (1 + safeSqrt(1 - c.sin2ThetaMax));
  return c;
}

float conePdf(const SphereCone& c) { return float(1.0 / (2 * M_PI * c.oneMinusCos)); }

// Duff et al.'s orthonormal basis (as Frame in core/vec.h), in double.
void basis(const D3& n, D3& s, D3& t) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  s = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
  t = {b, sign + n.y * n.y * a, -n.y};
}

std::optional<LightSample> sampleSphere(const Light& l, const Vec3& ref, Point2 u) {
  if (!(l.radius > 0) || !(l.area > 0)) return std::nullopt;
  const SphereCone cone = sphereCone(l, ref);
  LightSample s;
  if (cone.outside) {
    // Uniform in the cone (pbrt-v4 §6.2.4): 1 − cos θ = u0 (1 − cos θ_max), exact in double.
    // warps.h's sampleUniformCone is not used: its float cos θ near 1 cannot resolve small cones.
    const double oneMinusCosTheta = double(u.x) * cone.oneMinusCos;
    const double cosTheta = 1 - oneMinusCosTheta;
    const double sin2Theta = oneMinusCosTheta * (2 - oneMinusCosTheta);
    const double sinThetaMax = std::sqrt(cone.sin2ThetaMax);
    // The angle α at the centre between the direction to ref and the sampled point, from the
    // angles rather than a ray–sphere intersection (which loses the point for distant spheres).
    const double cosAlpha =
        sin2Theta / sinThetaMax + cosTheta * safeSqrt(1 - sin2Theta / cone.sin2ThetaMax);
    const double sinAlpha = safeSqrt(1 - cosAlpha * cosAlpha);
    const double phi = 2 * M_PI * double(u.y);
    const D3 axis = (1.0 / std::sqrt(cone.dist2)) * (toD(l.center) - toD(ref));  // ref → centre
    D3 bs, bt;
    basis(axis, bs, bt);
    const D3 n = -(sinAlpha * std::cos(phi) * bs + sinAlpha * std::sin(phi) * bt + cosAlpha * axis);
    s.p = toF(toD(l.center) + double(l.radius) * n);
    s.n = normalize(toF(n));
    s.pdf = conePdf(cone);
    s.radiance = l.emission;  // from outside one always sees the emitting outside
  } else {
    // From inside: uniform on the sphere's area, converted to solid angle (two-sided conversion,
    // |cos|). The inside does not emit, so the radiance is 0 — but the density is a valid one, and
    // pdf() reports the same, so MIS weights stay consistent (both estimators contribute 0).
    const Vec3 dir = sampleUniformSphere(u);
    s.p = l.center + l.radius * dir;
    s.n = normalize(s.p - l.center);
    s.pdf = areaPdfToSolidAngle(ref, s.p, s.n, l.area, /*oneSided=*/false);
    s.radiance = Color(0.0f);
  }
  const Vec3 d = s.p - ref;
  s.distance = length(d);
  if (!(s.distance > 0) || !(s.pdf > 0) || !std::isfinite(s.pdf)) return std::nullopt;
  s.wi = d / s.distance;
  return s;
}

// ---- triangle ------------------------------------------------------------------------------

// Completes a sample at point p of a triangle light sampled with solid-angle density pdf.
std::optional<LightSample> finishTriangleSample(const Light& l, const Vec3& ref, const Vec3& p,
                                                float pdf) {
  LightSample s;
  s.p = p;
  s.n = triangleNormal(l);
  const Vec3 d = p - ref;
  s.distance = length(d);
  if (!(s.distance > 0) || !(pdf > 0) || !std::isfinite(pdf)) return std::nullopt;
  s.wi = d / s.distance;
  s.pdf = pdf;
  s.radiance = l.emission;  // only reached with ref in front of the plane (Light::sample checks)
  return s;
}

std::optional<LightSample> sampleTriangleArea(const Light& l, const Vec3& ref, Point2 u) {
  const Point2 b = sampleUniformTriangle(u);
  const Vec3 p = l.p0 * b.x + l.p1 * b.y + l.p2 * (1.0f - b.x - b.y);
  return finishTriangleSample(l, ref, p,
                              areaPdfToSolidAngle(ref, p, triangleNormal(l), l.area, true));
}

std::optional<LightSample> sampleTriangleSpherical(const Light& l, const Vec3& ref, Point2 u,
                                                   double omega) {
  const D3 o = toD(ref), p0 = toD(l.p0), p1 = toD(l.p1), p2 = toD(l.p2);
  const std::optional<D3> w =
      sampleSphericalTriangle(normalize(p0 - o), normalize(p1 - o), normalize(p2 - o), omega, u);
  if (!w) return std::nullopt;
  // Where the direction meets the triangle (Möller–Trumbore), as barycentrics. They are clamped
  // into the triangle: the sampled direction lies inside the spherical triangle up to rounding.
  const D3 e1 = p1 - p0, e2 = p2 - p0, sv = o - p0;
  const D3 s1 = cross(*w, e2);
  const double divisor = dot(s1, e1);
  if (divisor == 0 || !std::isfinite(divisor)) return std::nullopt;
  double b1 = dot(sv, s1) / divisor;
  double b2 = dot(*w, cross(sv, e1)) / divisor;
  b1 = std::clamp(b1, 0.0, 1.0);
  b2 = std::clamp(b2, 0.0, 1.0);
  if (b1 + b2 > 1) {
    const double sum = b1 + b2;
    b1 /= sum;
    b2 /= sum;
  }
  const Vec3 p = toF((1 - b1 - b2) * p0 + b1 * p1 + b2 * p2);
  return finishTriangleSample(l, ref, p, float(1.0 / omega));
}

}  // namespace

std::optional<LightSample> Light::sample(const Vec3& ref, Point2 u, TriangleSampling mode) const {
  if (shape == Shape::Sphere) return sampleSphere(*this, ref, u);
  if (!(area > 0)) return std::nullopt;
  if (!inFrontOfTriangle(*this, ref)) return std::nullopt;  // behind or edge-on: density 0
  if (mode == TriangleSampling::SphericalTriangle) {
    const double omega = sphericalSamplingSolidAngle(*this, ref);
    if (omega > 0) return sampleTriangleSpherical(*this, ref, u, omega);
  }
  return sampleTriangleArea(*this, ref, u);
}

float Light::pdf(const Vec3& ref, const Vec3& pOnLight, [[maybe_unused]] const Vec3& nOnLight,
                 TriangleSampling mode) const {
  if (shape == Shape::Sphere) {
    if (!(radius > 0) || !(area > 0)) return 0;
    const SphereCone cone = sphereCone(*this, ref);
    if (cone.outside) return conePdf(cone);
    return areaPdfToSolidAngle(ref, pOnLight, normalize(pOnLight - center), area, false);
  }
  if (!(area > 0)) return 0;
  if (!inFrontOfTriangle(*this, ref)) return 0;
  if (mode == TriangleSampling::SphericalTriangle) {
    const double omega = sphericalSamplingSolidAngle(*this, ref);
    if (omega > 0) return float(1.0 / omega);
  }
  return areaPdfToSolidAngle(ref, pOnLight, triangleNormal(*this), area, true);
}

std::vector<Light> collectLights(const Scene& scene) {
  std::vector<Light> lights;
  const TriangleMesh& mesh = scene.mesh;
  for (size_t i = 0; i < mesh.size(); ++i) {
    const Material& m = scene.materials[mesh.materialIds[i]];
    if (!m.isEmissive()) continue;
    Light l{};
    l.shape = Light::Shape::Triangle;
    l.primitive = uint32_t(i);
    l.p0 = mesh.vertex(i, 0);
    l.p1 = mesh.vertex(i, 1);
    l.p2 = mesh.vertex(i, 2);
    l.emission = m.emission;
    l.area = 0.5f * length(cross(l.p1 - l.p0, l.p2 - l.p0));
    lights.push_back(l);
  }
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    const Sphere& sp = scene.spheres[i];
    const Material& m = scene.materials[sp.materialId];
    if (!m.isEmissive()) continue;
    Light l{};
    l.shape = Light::Shape::Sphere;
    l.primitive = uint32_t(i);
    l.center = sp.center;
    l.radius = sp.radius;
    l.emission = m.emission;
    l.area = 4 * kPi * sp.radius * sp.radius;
    lights.push_back(l);
  }
  return lights;
}

}  // namespace strata
