# Approximate OIT (issue 21): the common real-time approximations on the CPU, measured against
# the exact resolve of the same capture.
target_sources(deepimage_lib PRIVATE ApproxTechnique.cpp Wboit.cpp Mlab.cpp KBuffer.cpp
                                     AdaptiveTransparency.cpp MomentOit.cpp ResolveApprox.cpp
                                     ReversePrimitives.cpp MomentBounds.cpp)
