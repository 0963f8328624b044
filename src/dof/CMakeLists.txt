# Depth of field from deep images (thesis chapter 8). The thin lens is part of deepimage_lib
# (views name their DoF settings); HFR is its own library on top, so the OIT core does not
# carry it.
target_sources(deepimage_lib PRIVATE ThinLens.cpp DofHdr.cpp)
add_library(deepimage_dof STATIC HfrKernel.cpp HfrPyramid.cpp HfrComposite.cpp HfrCoverage.cpp
                                PeeledLayers.cpp NBuffers.cpp LensSamples.cpp RaysRender.cpp
                                LayersRender.cpp)
add_library(deepimage::dof ALIAS deepimage_dof)
target_include_directories(deepimage_dof PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(deepimage_dof PUBLIC deepimage::deepimage glm::glm
                                    PRIVATE $<BUILD_INTERFACE:deepimage_warnings> TBB::tbb)
