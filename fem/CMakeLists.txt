# vibrheo::fem: deal.II + SUNDIALS solvers that use a law of the rheology library to predict larger flows.
add_library(vibrheo_fem
  src/flow_2d.cpp
  src/granular_rheology.cpp
  src/layer_1d.cpp
  src/scene.cpp
  src/shear_cell_prediction.cpp
  src/incline_prediction.cpp
  src/solver_messages.cpp)
add_library(vibrheo::fem ALIAS vibrheo_fem)
target_include_directories(vibrheo_fem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# deal.II 9.4 exports its library with its dependencies as a list (DEAL_II_LIBRARIES_RELEASE) and its include
# folders; its headers are
# included as system headers so that our warnings stay about our code.
target_include_directories(vibrheo_fem SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(vibrheo_fem PRIVATE ${DEAL_II_USER_DEFINITIONS} $<$<CONFIG:Release>:NDEBUG>)
target_compile_features(vibrheo_fem PUBLIC cxx_std_20)
target_link_libraries(vibrheo_fem
  PUBLIC vibrheo::rheology
  PRIVATE ${DEAL_II_LIBRARIES_RELEASE} $<BUILD_INTERFACE:vibrheo_warnings>)
