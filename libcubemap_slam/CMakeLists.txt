# libcubemap_slam: the SLAM system on top of libcubemap, with its dataset I/O, trajectory
# evaluation and the synthetic sequence renderer.
find_package(nlohmann_json REQUIRED)
find_package(Ceres REQUIRED)

add_library(cubemap_slam
  src/rig.cc
  src/settings.cc
  src/slam_system.cc
  src/trajectory_recorder.cc
  src/system_info.cc
  src/eval/trajectory_evaluation.cc
  src/features/bow_matching.cc
  src/features/deferred_features.cc
  src/features/face_pyramid.cc
  src/features/orb_descriptor.cc
  src/features/hamming_distance.cc
  src/features/orb_extractor.cc
  src/features/orb_pattern.cc
  src/features/quadtree_spread.cc
  src/features/stereo_matching.cc
  src/eval/trajectory_plot.cc
  src/init/initial_map.cc
  src/init/rig_initializer.cc
  src/init/stream_initializer.cc
  src/init/stereo_initializer.cc
  src/init/two_view_initializer.cc
  src/io/atomic_file.cc
  src/io/binary_io.cc
  src/io/map_file.cc
  src/io/dataset.cc
  src/io/rig_dataset.cc
  src/io/gray_image.cc
  src/io/image_header.cc
  src/io/text_records.cc
  src/io/tum_trajectory.cc
  src/map/correction_log.cc
  src/map/covisibility_graph.cc
  src/map/map.cc
  src/map/map_atlas.cc
  src/map/map_contents.cc
  src/map/map_elements.cc
  src/map/map_store.cc
  src/map/map_update_gate.cc
  src/mapping/local_mapper.cc
  src/loop/loop_closer.cc
  src/loop/loop_correction.cc
  src/loop/loop_detector.cc
  src/loop/loop_matching.cc
  src/loop/map_merging.cc
  src/loop/merge_reach.cc
  src/loop/way_from.cc
  src/mapping/map_culling.cc
  src/mapping/point_creation.cc
  src/mapping/point_fusion.cc
  src/place/bow_vector.cc
  src/place/keyframe_database.cc
  src/place/training_descriptors.cc
  src/place/vocabulary.cc
  src/place/vocabulary_io.cc
  src/optim/attached_camera_cost.cc
  src/optim/bundle_adjustment.cc
  src/optim/face_cost_functions.cc
  src/optim/map_optimization.cc
  src/optim/pose_graph.cc
  src/optim/pose_manifold.cc
  src/optim/pose_optimization.cc
  src/optim/residual_metric.cc
  src/optim/similarity_refinement.cc
  src/synth/builtin_rigs.cc
  src/synth/camera_effects.cc
  src/synth/fisheye_renderer.cc
  src/synth/random_scenes.cc
  src/synth/random_sequence.cc
  src/synth/scenarios.cc
  src/synth/scene.cc
  src/synth/smooth_trajectory.cc
  src/synth/texture.cc
  src/tracking/keyframe_decision.cc
  src/tracking/keyframe_matching.cc
  src/tracking/local_map.cc
  src/tracking/motion_model.cc
  src/tracking/projection_search.cc
  src/tracking/relocalization.cc
  src/tracking/camera_reach.cc
  src/tracking/frame_tracking.cc
  src/tracking/map_reset.cc
  src/tracking/recovery_confirmation.cc
  src/tracking/tracked_frame.cc
  src/tracking/tracker.cc
)
add_library(cubemap::slam ALIAS cubemap_slam)
# Under ThreadSanitizer the renderer of the synthetic sequences is left uninstrumented: it
# makes the threaded end-to-end tests' input on one thread, shares nothing with the SLAM
# threads, and would otherwise be most of those tests' time (scripts/tsan.sh).
if(CUBEMAP_SANITIZE MATCHES "thread")
  set_source_files_properties(src/synth/fisheye_renderer.cc src/synth/scene.cc
                              src/synth/texture.cc PROPERTIES COMPILE_OPTIONS -fno-sanitize=thread)
endif()
set_target_properties(cubemap_slam PROPERTIES EXPORT_NAME slam)
target_include_directories(cubemap_slam PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cubemap_slam
  PUBLIC cubemap::cubemap opencv_core Ceres::ceres
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_features2d nlohmann_json::nlohmann_json)
cubemap_enable_warnings(cubemap_slam)

# Installed beside cubemap::cubemap (find_package(cubemap CONFIG) gives both): the library,
# its public headers, and the default ORB vocabulary (cubemap_VOCABULARY in the config).
install(TARGETS cubemap_slam EXPORT cubemapTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/cubemap_slam DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${PROJECT_SOURCE_DIR}/data/vocabulary/orb_k10_l4.cmvoc"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/cubemap_slam")
