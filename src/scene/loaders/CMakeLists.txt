target_sources(deepimage_lib PRIVATE
  AssimpLoader.cpp
  GltfCheck.cpp
  JsonSceneLoader.cpp
  MeshCache.cpp
  MeshNormals.cpp
  ObjCheck.cpp
  ObjPlainParser.cpp
  PlyCheck.cpp
  ReferencedFiles.cpp
  TextureLoader.cpp)
