"""Video standards and camera calibration (Appendix B.10-B.11).

Camera calibration of Parent's Appendix B.11 (pinhole camera, no lens distortion)
---------------------------------------------------------------------------------
``CalibrationResult``, ``MAX_FOCAL_RSD``, ``MAX_POINTS``, ``MIN_POINTS``,
``WARN_FOCAL_RSD``, ``blender_camera_parameters``, ``calibrate``,
``nearest_rotation_quaternion``, ``project``

Standards for moving pictures of Parent's Appendix B.10
-------------------------------------------------------
``CHROMA_SCHEMES``, ``STANDARDS``, ``VideoStandard``,
``blender_render_settings``, ``frame_to_seconds``, ``frame_to_timecode``,
``frames_to_timecode_fields``, ``rgb_to_yuv``, ``rate_from_blender``,
``rgb_to_ycbcr``, ``standard``, ``subsample_chroma``,
``timecode_fields_to_frames``, ``timecode_to_frame``, ``upsample_chroma``,
``ycbcr_matrix``, ``ycbcr_to_rgb``, ``yuv_to_rgb``
"""

# Each private module lists its public names in its __all__; the package re-exports them.
from . import _calibration, _video
from ._calibration import *  # noqa: F403
from ._video import *  # noqa: F403

__all__ = [*_calibration.__all__, *_video.__all__]
