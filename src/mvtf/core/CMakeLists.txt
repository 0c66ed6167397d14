target_sources(mvtf PRIVATE error.cpp dtype.cpp grid.cpp volume.cpp multivolume.cpp labels.cpp
  slice.cpp orientation.cpp quantize.cpp json_limit.cpp)
