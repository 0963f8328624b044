target_sources(deepimage_lib PRIVATE MeshBuilder.cpp Grids.cpp Planes.cpp Tori.cpp Hairball.cpp
                                     Smoke.cpp Fence.cpp PowerPlant.cpp RealScenes.cpp
                                     ShipInBottle.cpp Bridge.cpp)
