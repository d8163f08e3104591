"""
vlcloc: camera-based visible light positioning (compiled core). Units are SI and radians; quaternions are numpy [w, x, y, z]; pixel (0, 0) is the centre of the top-left pixel. Per-frame outcomes are values carrying a Reason; broken configuration raises.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AndroidOrientation', 'AttitudeMeasurement', 'AttitudeNoise', 'AttitudeSample', 'CalibrationFormat', 'Camera', 'CameraFile', 'CameraResponse', 'CentrePose', 'CentreSolution', 'CodeCheckOptions', 'CodeCheckResult', 'CodePairCheck', 'CrlbResult', 'DEFAULT_H264_CRF', 'Dataset', 'DatasetError', 'DecodeResult', 'DecoderOptions', 'DetectedLamp', 'DeviceMounting', 'Distractor', 'Ellipse', 'ErrorStats', 'ExactOptions', 'ExactSolution', 'FrameEncoding', 'FrameOutcome', 'FrameRecord', 'GlarePsf', 'GroundTruthSample', 'ImageConic', 'Lamp', 'LampCentreObservation', 'LampCode', 'LampObservation', 'LampRadiance', 'LampRelative', 'LampSighting', 'LampSurvey', 'LampSurveyStatus', 'LampTruth', 'LedMap', 'LineTimeEstimate', 'LocalizationMethod', 'LocalizationResult', 'Localizer', 'LocalizerOptions', 'LocalizerTrack', 'MeasuredCode', 'P3pOptions', 'PI', 'PatentAngles', 'PatentLampObservation', 'PatentOptions', 'PatentProblem', 'PatentRollConvention', 'PatentSolution', 'PatentZPairing', 'PnpOptions', 'Pose', 'Readout', 'ReadoutMotion', 'ReadoutRotationOptions', 'Reason', 'RefinementBackend', 'RefinementOptions', 'RefinementResult', 'RejectedBlob', 'RenderOptions', 'RenderedFrame', 'ReplayOptions', 'ReplayResult', 'ReplaySummary', 'SimulationScene', 'SimulationSummary', 'SolverChoice', 'StripeCode', 'StripeDecoder', 'StripeFit', 'StripeHypothesis', 'SurveyOptions', 'SurveyResult', 'ToneCurve', 'Trajectory', 'Up2pOptions', 'VideoCodec', 'VideoReader', 'VideoWriter', 'YawOffset', 'android_orientation', 'attitude_from_patent_angles', 'bearing_enu', 'built_with_ceres', 'centre_reprojection_residual_px', 'check_codes', 'code_distance', 'conic_from_ellipse', 'conic_reprojection_residual_px', 'convert_dataset', 'deg_to_rad', 'disk_image_conic', 'distort_normalized', 'draw_decode_overlay', 'ellipse_from_conic', 'enu_from_android', 'enu_from_map', 'error_stats', 'estimate_line_time_s', 'fit_conic_direct', 'fit_stripe_profile', 'glare_halo_profile', 'glare_halo_radius_px', 'groundtruth_at', 'interpolate_attitude', 'lamp_image_center_px', 'lamp_radiance', 'load_camera', 'load_camera_file', 'load_led_map', 'load_simulation_scene', 'localize_lamps', 'locate_lamp_gravity', 'map_from_enu', 'normalize_conic', 'normalized_to_pixel', 'parse_solver_choice', 'parse_video_frame_name', 'patent_angles_from_attitude', 'pixel_to_normalized', 'polar', 'pole', 'pose_crlb', 'pwm_on_fraction', 'rad_to_deg', 'read_dataset', 'read_image', 'readout_duration_s', 'readout_rotation_from_imu', 'readout_time_s', 'refine_pose', 'refinement_backend_available', 'render_frame', 'replay_dataset', 'rot_x', 'rot_y', 'rot_z', 'sampson_distance', 'sampson_distances', 'save_camera', 'save_led_map', 'scene_frame_count', 'simulate_dataset', 'simulation_preset', 'simulation_preset_description', 'simulation_preset_names', 'solve_multi_lamp_gravity', 'solve_one_lamp_compass', 'solve_p3p_centres', 'solve_pnp_lamps', 'solve_two_lamp_exact', 'solve_two_led_patent', 'solve_up2p_centres', 'summary_text', 'survey', 'survey_available', 'test_stripe_hypothesis', 'trajectory_pose', 'tum_line', 'up_in_camera', 'vanishing_line', 'version', 'video_codec_available', 'video_frame_name', 'vignetting_factor', 'wrap_2pi', 'wrap_pi', 'write_dataset_index', 'write_error_plot', 'write_frame_table_csv', 'write_image', 'write_png', 'write_report_json', 'write_tum_trajectory']
class AndroidOrientation:
    """
    Android SensorManager.getOrientation angles of the device (radians).
    """
    def __init__(self, azimuth_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0, pitch_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0, roll_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def azimuth_rad(self) -> float:
        """
        Heading of device +y, clockwise from north.
        """
    @azimuth_rad.setter
    def azimuth_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch_rad(self) -> float:
        """
        About -x, in [-pi/2, pi/2].
        """
    @pitch_rad.setter
    def pitch_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roll_rad(self) -> float:
        """
        About y, in (-pi, pi].
        """
    @roll_rad.setter
    def roll_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class AttitudeMeasurement:
    """
    The angle sensor's camera attitude in the map frame, with its accuracy: gravity (tilt) accurate, yaw from a noisy compass.
    """
    def __init__(self, R_map_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"] = ..., gravity_sigma_rad: typing.SupportsFloat | typing.SupportsIndex = 0.005235987755982988, yaw_sigma_rad: typing.SupportsFloat | typing.SupportsIndex = 0.05235987755982988, has_yaw: bool = True) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def R_map_cam(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        Measured camera attitude, map frame.
        """
    @R_map_cam.setter
    def R_map_cam(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def gravity_sigma_rad(self) -> float:
        """
        1 sigma per tilt axis.
        """
    @gravity_sigma_rad.setter
    def gravity_sigma_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def has_yaw(self) -> bool:
        """
        False: only gravity is meaningful.
        """
    @has_yaw.setter
    def has_yaw(self, arg0: bool) -> None:
        ...
    @property
    def yaw_sigma_rad(self) -> float:
        """
        1 sigma of the compass.
        """
    @yaw_sigma_rad.setter
    def yaw_sigma_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class AttitudeNoise:
    """
    Errors of the simulated angle sensor.
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def correlation_time_s(self) -> float:
        ...
    @correlation_time_s.setter
    def correlation_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity_sigma_rad(self) -> float:
        ...
    @gravity_sigma_rad.setter
    def gravity_sigma_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def white_fraction(self) -> float:
        ...
    @white_fraction.setter
    def white_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_sigma_rad(self) -> float:
        ...
    @yaw_sigma_rad.setter
    def yaw_sigma_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class AttitudeSample:
    """
    imu.csv row: R_enu_cam as a quaternion [w, x, y, z].
    """
    def __init__(self, timestamp_ns: typing.SupportsInt | typing.SupportsIndex = 0, q_enu_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"] = ...) -> None:
        ...
    @property
    def q_enu_cam(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        [w, x, y, z].
        """
    @q_enu_cam.setter
    def q_enu_cam(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]) -> None:
        ...
    @property
    def timestamp_ns(self) -> int:
        ...
    @timestamp_ns.setter
    def timestamp_ns(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class CalibrationFormat:
    """
    Calibration file layout load_camera_file found.
    
    Members:
    
      OPENCV
    
      ROS
    
      KALIBR
    """
    KALIBR: typing.ClassVar[CalibrationFormat]  # value = <CalibrationFormat.KALIBR: 2>
    OPENCV: typing.ClassVar[CalibrationFormat]  # value = <CalibrationFormat.OPENCV: 0>
    ROS: typing.ClassVar[CalibrationFormat]  # value = <CalibrationFormat.ROS: 1>
    __members__: typing.ClassVar[dict[str, CalibrationFormat]]  # value = {'OPENCV': <CalibrationFormat.OPENCV: 0>, 'ROS': <CalibrationFormat.ROS: 1>, 'KALIBR': <CalibrationFormat.KALIBR: 2>}
    @typing.overload
    def __eq__(self, other: CalibrationFormat) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: CalibrationFormat) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Camera:
    """
    Pinhole camera with OpenCV's 8-coefficient radial-tangential distortion and a rolling shutter. Camera frame: x right, y down, z forward (OpenCV).
    """
    def __init__(self, width: typing.SupportsInt | typing.SupportsIndex = 0, height: typing.SupportsInt | typing.SupportsIndex = 0, K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"] = ..., distortion: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ..., line_time_s: typing.SupportsFloat | typing.SupportsIndex = 0.0, readout: Readout = ..., exposure_s: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        K: 3x3 camera matrix; distortion: up to 8 OpenCV coefficients (k1 k2 p1 p2 k3 k4 k5 k6), missing ones are 0; line_time_s: start of exposure of line k+1 minus line k; exposure_s: exposure of one line (0 = unknown).
        """
    def __repr__(self) -> str:
        ...
    def project(self, X_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"] | None:
        """
        Camera-frame point -> distorted pixel (as cv::projectPoints), or None at/behind the camera.
        """
    def project_points(self, X_cam: typing.Any) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.bool]]:
        """
        N x 3 camera-frame points -> (N x 2 pixels, N bools). Points at/behind the camera give False and pixel (0, 0).
        """
    def undistort_pixel(self, px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"] | None:
        """
        Distorted pixel -> the pixel an ideal camera with the same K sees, or None.
        """
    def undistort_to_normalized(self, px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"] | None:
        """
        Distorted pixel -> undistorted normalised point (x/z, y/z), or None if it fails.
        """
    def validate(self) -> str | None:
        """
        What makes the camera unusable, or None when it is valid.
        """
    @property
    def K(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        3x3 camera matrix.
        """
    @K.setter
    def K(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def cx(self) -> float:
        """
        Principal point x, pixels.
        """
    @property
    def cy(self) -> float:
        """
        Principal point y, pixels.
        """
    @property
    def distortion(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        OpenCV distortion (k1, k2, p1, p2, k3, k4, k5, k6); assign up to 8 values.
        """
    @distortion.setter
    def distortion(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def exposure_s(self) -> float:
        """
        Exposure of one line, seconds (0 = unknown).
        """
    @exposure_s.setter
    def exposure_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fx(self) -> float:
        """
        Focal length along x, pixels.
        """
    @property
    def fy(self) -> float:
        """
        Focal length along y, pixels.
        """
    @property
    def has_distortion(self) -> bool:
        """
        Any non-zero distortion coefficient.
        """
    @property
    def height(self) -> int:
        """
        Image height, pixels.
        """
    @height.setter
    def height(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def line_count(self) -> int:
        """
        Number of lines the rolling shutter reads.
        """
    @property
    def line_time_s(self) -> float:
        """
        Rolling-shutter line time, seconds.
        """
    @line_time_s.setter
    def line_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def principal_point(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        (cx, cy), pixels.
        """
    @property
    def readout(self) -> Readout:
        """
        Readout direction.
        """
    @readout.setter
    def readout(self, arg0: Readout) -> None:
        ...
    @property
    def width(self) -> int:
        """
        Image width, pixels.
        """
    @width.setter
    def width(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class CameraFile:
    """
    A camera read from a calibration file and the format found.
    """
    @property
    def camera(self) -> Camera:
        ...
    @property
    def format(self) -> CalibrationFormat:
        ...
class CameraResponse:
    """
    Camera output beyond the raw sensor: vignetting (1 + a q^2)^-2 with 1 - vignetting_loss at the farthest corner, per-channel colours of lamps and ambient (3 channels), tone curve v^(1/gamma).
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    def is_identity(self) -> bool:
        """
        True for the raw sensor output (the default).
        """
    @property
    def ambient_colour_bgr(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Per-channel gains (B, G, R) of the ambient.
        """
    @ambient_colour_bgr.setter
    def ambient_colour_bgr(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def gamma(self) -> float:
        """
        Tone curve exponent, [1, 4]; 1 = linear.
        """
    @gamma.setter
    def gamma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lamp_colour_bgr(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Per-channel gains (B, G, R) of the lamps' light.
        """
    @lamp_colour_bgr.setter
    def lamp_colour_bgr(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def vignetting_loss(self) -> float:
        """
        Illumination lost at the farthest corner, [0, 1).
        """
    @vignetting_loss.setter
    def vignetting_loss(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CentrePose:
    """
    One pose a centre solver found.
    """
    @property
    def compass_disagreement_rad(self) -> float:
        """
        up2p with a compass: solved yaw minus the compass's; 0 otherwise.
        """
    @property
    def map_from_cam(self) -> Pose:
        """
        Camera-to-map pose.
        """
    @property
    def residual_px(self) -> float:
        """
        RMS centre reprojection over the lamps used, ideal px.
        """
class CentreSolution:
    """
    Every pose a centre solver found, best first, and why it failed.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def best(self) -> CentrePose:
        """
        poses[0]: the answer when ok.
        """
    @property
    def inlier_mask(self) -> int:
        """
        Bit i set: observation i was used.
        """
    @property
    def lamps_used(self) -> int:
        ...
    @property
    def ok(self) -> bool:
        ...
    @property
    def poses(self) -> list[CentrePose]:
        """
        The candidates, best first (also for AMBIGUOUS).
        """
    @property
    def reason(self) -> Reason:
        ...
    @property
    def why(self) -> str:
        ...
class CodeCheckOptions:
    """
    Options of check_codes.
    """
    decoder: DecoderOptions
    render: RenderOptions
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def min_radius_px(self) -> float:
        """
        Smallest lamp image radius, pixels.
        """
    @min_radius_px.setter
    def min_radius_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def renders_per_lamp(self) -> int:
        ...
    @renders_per_lamp.setter
    def renders_per_lamp(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def screen_distance(self) -> float:
        """
        Pairs closer than this (decoder tolerance units) are rendered and decoded.
        """
    @screen_distance.setter
    def screen_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class CodeCheckResult:
    """
    check_codes' answer.
    """
    @property
    def confused_pairs(self) -> int:
        ...
    @property
    def exposure_s(self) -> float:
        ...
    @property
    def lamps(self) -> list[LampCode]:
        ...
    @property
    def line_time_s(self) -> float:
        ...
    @property
    def pairs(self) -> list[CodePairCheck]:
        """
        Every pair, by increasing distance.
        """
class CodePairCheck:
    """
    One pair of codes: distance, renders, verdict, suggestion.
    """
    @property
    def a(self) -> int:
        ...
    @property
    def ambiguous(self) -> int:
        ...
    @property
    def b(self) -> int:
        ...
    @property
    def confused(self) -> bool:
        ...
    @property
    def distance(self) -> float:
        ...
    @property
    def read_as_other(self) -> int:
        ...
    @property
    def rendered(self) -> bool:
        ...
    @property
    def renders(self) -> int:
        ...
    @property
    def suggested_frequency_hz(self) -> float:
        ...
    @property
    def suggestion(self) -> str:
        ...
    @property
    def suggestion_verified(self) -> bool:
        ...
    @property
    def unread(self) -> int:
        ...
class CrlbResult:
    """
    Cramer-Rao bound on the pose.
    """
    def __repr__(self) -> str:
        ...
    @property
    def covariance_bound(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        ...
    @property
    def fisher_information(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        ...
    @property
    def ok(self) -> bool:
        ...
    @property
    def position_rmse_bound_m(self) -> float:
        ...
    @property
    def position_sigma_bound_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def reason(self) -> Reason:
        ...
    @property
    def rotation_rmse_bound_rad(self) -> float:
        ...
    @property
    def why(self) -> str:
        ...
class Dataset:
    """
    A dataset folder's index (not the images). List fields are copies; the *_ns/_positions/_quaternions properties are numpy arrays (quaternions [w, x, y, z]).
    """
    camera: Camera
    camera_format: CalibrationFormat
    leds: LedMap
    root: str
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def frame_path(self, i: typing.SupportsInt | typing.SupportsIndex) -> str:
        """
        root/frames/filename of frame i (IndexError).
        """
    @property
    def frame_timestamps_ns(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        """
        int64 array of the frames' timestamps.
        """
    @property
    def frames(self) -> list[FrameRecord]:
        ...
    @frames.setter
    def frames(self, arg0: collections.abc.Sequence[FrameRecord]) -> None:
        ...
    @property
    def groundtruth(self) -> list[GroundTruthSample]:
        ...
    @groundtruth.setter
    def groundtruth(self, arg0: collections.abc.Sequence[GroundTruthSample]) -> None:
        ...
    @property
    def groundtruth_positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        N x 3 true optical centres.
        """
    @property
    def groundtruth_quaternions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 4]"]:
        """
        N x 4 true q_map_cam, [w, x, y, z].
        """
    @property
    def groundtruth_timestamps_ns(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def has_groundtruth(self) -> bool:
        ...
    @property
    def has_imu(self) -> bool:
        ...
    @property
    def imu(self) -> list[AttitudeSample]:
        ...
    @imu.setter
    def imu(self, arg0: collections.abc.Sequence[AttitudeSample]) -> None:
        ...
class DatasetError(ValueError):
    """
    A broken configuration or dataset index. str(e) is 'FILE:LINE: FIELD: message'; the attributes file, line (1-based, 0 when unknown), field and message carry the parts.
    """
class DecodeResult:
    """
    What the decoder found in one frame.
    """
    def __init__(self) -> None:
        """
        An empty result (e.g. 'no previous frame' for track()).
        """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def decode_ms(self) -> float:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def lamps(self) -> list:
        """
        The lamps found (list of DetectedLamp, views into this result).
        """
    @property
    def matched_ids(self) -> list[str]:
        """
        Ids of the lamps matched to the map (reason OK).
        """
    @property
    def ok(self) -> bool:
        """
        reason == Reason.OK
        """
    @property
    def reason(self) -> Reason:
        """
        OK (a lamp identified), UNKNOWN_LAMP, NO_LAMP or INVALID_INPUT.
        """
    @property
    def rejected(self) -> list:
        """
        The blobs rejected (list of RejectedBlob).
        """
    @property
    def used_tracking(self) -> bool:
        ...
    @property
    def why(self) -> str:
        """
        The outcome in words.
        """
    @property
    def width(self) -> int:
        ...
class DecoderOptions:
    """
    Options of the stripe decoder (docs/decoding.md); defaults are the library's.
    """
    stripe_blur_from_rim: bool
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def ambiguity_margin(self) -> float:
        ...
    @ambiguity_margin.setter
    def ambiguity_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def blur_ratio(self) -> float:
        """
        ... or above this times the frame's median rim blur.
        """
    @blur_ratio.setter
    def blur_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def close_lines(self) -> int:
        ...
    @close_lines.setter
    def close_lines(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def coarse_search(self) -> bool:
        """
        Search frames far above max_search_pixels (33 MP) coarse to fine: faster; off by default (a box can hold one band of a bare LED's halo, read as another lamp).
        """
    @coarse_search.setter
    def coarse_search(self, arg0: bool) -> None:
        ...
    @property
    def duty_tolerance(self) -> float:
        ...
    @duty_tolerance.setter
    def duty_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def exposure_s(self) -> float:
        ...
    @exposure_s.setter
    def exposure_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def frequency_tolerance(self) -> float:
        ...
    @frequency_tolerance.setter
    def frequency_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_candidates(self) -> int:
        ...
    @max_candidates.setter
    def max_candidates(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_rim_blur_px(self) -> float:
        """
        A blob with a map lamp's stripes but a rim blur above this is a reflection (1920 px frame).
        """
    @max_rim_blur_px.setter
    def max_rim_blur_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_rim_rms_px(self) -> float:
        ...
    @max_rim_rms_px.setter
    def max_rim_rms_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_search_pixels(self) -> float:
        ...
    @max_search_pixels.setter
    def max_search_pixels(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_brightness_ratio(self) -> float:
        """
        A blob dimmer than this x the median on-level of the frame's other identified lamps is a reflection (0 disables the test).
        """
    @min_brightness_ratio.setter
    def min_brightness_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_confidence(self) -> float:
        ...
    @min_confidence.setter
    def min_confidence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_fit_r2(self) -> float:
        ...
    @min_fit_r2.setter
    def min_fit_r2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_modulation(self) -> float:
        ...
    @min_modulation.setter
    def min_modulation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_periods(self) -> float:
        ...
    @min_periods.setter
    def min_periods(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_radius_px(self) -> float:
        ...
    @min_radius_px.setter
    def min_radius_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roi_growth(self) -> float:
        ...
    @roi_growth.setter
    def roi_growth(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roi_margin_px(self) -> float:
        ...
    @roi_margin_px.setter
    def roi_margin_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stripe_blur_prior_px(self) -> float:
        ...
    @stripe_blur_prior_px.setter
    def stripe_blur_prior_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stripe_blur_sigma_px(self) -> float:
        ...
    @stripe_blur_sigma_px.setter
    def stripe_blur_sigma_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stripe_id_test(self) -> bool:
        """
        Where the standard errors give no clean match, test each lamp near in frequency on the line profile itself (test_stripe_hypothesis).
        """
    @stripe_id_test.setter
    def stripe_id_test(self, arg0: bool) -> None:
        ...
    @property
    def tone_curve(self) -> ToneCurve:
        """
        Under an unknown tone curve the duty tolerance of the ID match is widened by half the stripe ramps' width over the period, (exposure + 2 x blur) / period: the curve moves the duty the linear stripe model reads, not the frequency.
        """
    @tone_curve.setter
    def tone_curve(self, arg0: ToneCurve) -> None:
        ...
class DetectedLamp:
    """
    A lamp the decoder found (raw, distorted pixels).
    """
    def __repr__(self) -> str:
        ...
    @property
    def area_px(self) -> float:
        ...
    @property
    def blur_sigma_px(self) -> float:
        ...
    @property
    def confidence(self) -> float:
        """
        [0, 1]; 0 when not matched.
        """
    @property
    def conic_undistorted(self) -> vlcloc._core.ImageConic | None:
        """
        Conic fitted to the undistorted rim points (what the solvers take), or None.
        """
    @property
    def conic_usable(self) -> bool:
        """
        The ellipse is a conic the solvers can use (a crisp rim); False: the lamp is used as a bearing to its centre.
        """
    @property
    def duty_cycle(self) -> float:
        ...
    @property
    def duty_sigma(self) -> float:
        """
        Standard error of duty_cycle (0 when unknown).
        """
    @property
    def ellipse(self) -> Ellipse:
        """
        Ellipse in raw pixels.
        """
    @property
    def exposure_lines(self) -> float:
        """
        Exposure smoothing of the stripes used by the fit, lines.
        """
    @property
    def frequency_duty_correlation(self) -> float:
        ...
    @property
    def frequency_hz(self) -> float:
        ...
    @property
    def frequency_sigma_hz(self) -> float:
        """
        Standard error of frequency_hz from the stripe fit (0 when unknown).
        """
    @property
    def id(self) -> str:
        """
        Matched lamp id ('' when unknown).
        """
    @property
    def map_index(self) -> int | None:
        """
        Index into LedMap.lamps when matched, else None.
        """
    @property
    def modulation(self) -> float:
        ...
    @property
    def ok(self) -> bool:
        """
        reason == Reason.OK
        """
    @property
    def on_border(self) -> bool:
        ...
    @property
    def on_level(self) -> float:
        """
        Level when on above the ambient, grey levels, from the stripe model.
        """
    @property
    def period_lines(self) -> float:
        ...
    @property
    def periods_in_view(self) -> float:
        ...
    @property
    def phase(self) -> float:
        ...
    @property
    def reason(self) -> Reason:
        """
        OK, UNKNOWN_LAMP, AMBIGUOUS or OUTLIER.
        """
    @property
    def rim_points_px(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        N x 2 sub-pixel rim points (inliers), raw pixels.
        """
    @property
    def rim_rms_px(self) -> float:
        ...
    @property
    def stripe_blur_lines(self) -> float:
        """
        Blur across lines fitted to the stripes (post-readout), lines.
        """
    @property
    def stripes(self) -> int:
        ...
    @property
    def why(self) -> str:
        """
        The reason in words (empty when ok).
        """
class DeviceMounting:
    """
    How the camera sits in the device: R_dev_cam.
    """
    @staticmethod
    def back_camera() -> DeviceMounting:
        """
        Back camera of a phone held screen-down.
        """
    @staticmethod
    def screen_camera() -> DeviceMounting:
        """
        Screen-side camera (identity), the default.
        """
    def __init__(self, R_dev_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"] = ...) -> None:
        ...
    @property
    def R_dev_cam(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        Camera-frame -> device-frame rotation.
        """
    @R_dev_cam.setter
    def R_dev_cam(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
class Distractor:
    """
    A light source not in the LED map (what a decoder must reject).
    """
    class Kind:
        """
        Members:
        
          UNMODULATED_LAMP
        
          WINDOW
        
          REFLECTION
        """
        REFLECTION: typing.ClassVar[Distractor.Kind]  # value = <Kind.REFLECTION: 2>
        UNMODULATED_LAMP: typing.ClassVar[Distractor.Kind]  # value = <Kind.UNMODULATED_LAMP: 0>
        WINDOW: typing.ClassVar[Distractor.Kind]  # value = <Kind.WINDOW: 1>
        __members__: typing.ClassVar[dict[str, Distractor.Kind]]  # value = {'UNMODULATED_LAMP': <Kind.UNMODULATED_LAMP: 0>, 'WINDOW': <Kind.WINDOW: 1>, 'REFLECTION': <Kind.REFLECTION: 2>}
        @typing.overload
        def __eq__(self, other: Distractor.Kind) -> bool:
            ...
        @typing.overload
        def __eq__(self, other: typing.Any) -> bool:
            ...
        def __getstate__(self) -> int:
            ...
        def __hash__(self) -> int:
            ...
        def __index__(self) -> int:
            ...
        def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __int__(self) -> int:
            ...
        @typing.overload
        def __ne__(self, other: Distractor.Kind) -> bool:
            ...
        @typing.overload
        def __ne__(self, other: typing.Any) -> bool:
            ...
        def __repr__(self) -> str:
            ...
        def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __str__(self) -> str:
            ...
        @property
        def name(self) -> str:
            ...
        @property
        def value(self) -> int:
            ...
    kind: Distractor.Kind
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def blur_sigma_px(self) -> float:
        ...
    @blur_sigma_px.setter
    def blur_sigma_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def brightness(self) -> float:
        ...
    @brightness.setter
    def brightness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @position_m.setter
    def position_m(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def radius_m(self) -> float:
        ...
    @radius_m.setter
    def radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def size_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @size_m.setter
    def size_m(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def source_lamp(self) -> int:
        ...
    @source_lamp.setter
    def source_lamp(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_rad(self) -> float:
        ...
    @yaw_rad.setter
    def yaw_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Ellipse:
    """
    Ellipse in pixels: centre, semi-axes a >= b > 0, angle of the major axis from the image x axis towards +y (radians).
    """
    def __init__(self, center_px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"] = ..., semi_major_px: typing.SupportsFloat | typing.SupportsIndex = 0.0, semi_minor_px: typing.SupportsFloat | typing.SupportsIndex = 0.0, angle_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def point_at(self, theta: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        The point at parameter angle theta (radians).
        """
    @property
    def angle_rad(self) -> float:
        """
        Major-axis angle, radians.
        """
    @angle_rad.setter
    def angle_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def center_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Centre, pixels.
        """
    @center_px.setter
    def center_px(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def semi_major_px(self) -> float:
        """
        Semi-major axis a, pixels.
        """
    @semi_major_px.setter
    def semi_major_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def semi_minor_px(self) -> float:
        """
        Semi-minor axis b, pixels.
        """
    @semi_minor_px.setter
    def semi_minor_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ErrorStats:
    """
    count, median, p90, max, rmse of an error.
    """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        ...
    @property
    def count(self) -> int:
        ...
    @property
    def max(self) -> float:
        ...
    @property
    def median(self) -> float:
        ...
    @property
    def p90(self) -> float:
        ...
    @property
    def rmse(self) -> float:
        ...
class ExactOptions:
    """
    Options of the exact closed-form solvers.
    """
    compute_residual: bool
    reject_outliers: bool
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def max_compass_disagreement_rad(self) -> float:
        """
        0 = no compass check.
        """
    @max_compass_disagreement_rad.setter
    def max_compass_disagreement_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_threshold_px(self) -> float:
        ...
    @outlier_threshold_px.setter
    def outlier_threshold_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ExactSolution:
    """
    Pose from an exact solver (or the PnP), with why it failed.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def compass_disagreement_rad(self) -> float:
        ...
    @property
    def inlier_mask(self) -> int:
        """
        Bit i set: observation i was used.
        """
    @property
    def lamps_used(self) -> int:
        ...
    @property
    def map_from_cam(self) -> Pose:
        """
        Camera-to-map pose.
        """
    @property
    def ok(self) -> bool:
        ...
    @property
    def reason(self) -> Reason:
        ...
    @property
    def residual_px(self) -> float:
        """
        RMS conic reprojection over the lamps used.
        """
    @property
    def why(self) -> str:
        ...
    @property
    def yaw_rad(self) -> float:
        ...
class FrameEncoding:
    """
    How convert_dataset writes the frames.
    """
    class Kind:
        """
        Members:
        
          STILLS
        
          VIDEO
        """
        STILLS: typing.ClassVar[FrameEncoding.Kind]  # value = <Kind.STILLS: 0>
        VIDEO: typing.ClassVar[FrameEncoding.Kind]  # value = <Kind.VIDEO: 1>
        __members__: typing.ClassVar[dict[str, FrameEncoding.Kind]]  # value = {'STILLS': <Kind.STILLS: 0>, 'VIDEO': <Kind.VIDEO: 1>}
        @typing.overload
        def __eq__(self, other: FrameEncoding.Kind) -> bool:
            ...
        @typing.overload
        def __eq__(self, other: typing.Any) -> bool:
            ...
        def __getstate__(self) -> int:
            ...
        def __hash__(self) -> int:
            ...
        def __index__(self) -> int:
            ...
        def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __int__(self) -> int:
            ...
        @typing.overload
        def __ne__(self, other: FrameEncoding.Kind) -> bool:
            ...
        @typing.overload
        def __ne__(self, other: typing.Any) -> bool:
            ...
        def __repr__(self) -> str:
            ...
        def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __str__(self) -> str:
            ...
        @property
        def name(self) -> str:
            ...
        @property
        def value(self) -> int:
            ...
    kind: FrameEncoding.Kind
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def codec(self) -> VideoCodec:
        """
        VIDEO: FFV1 (.mkv) or H264 (.mp4).
        """
    @codec.setter
    def codec(self, arg0: VideoCodec) -> None:
        ...
    @property
    def fps(self) -> float:
        """
        VIDEO: the container's nominal rate.
        """
    @fps.setter
    def fps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def h264_crf(self) -> int:
        """
        VIDEO, H264: x264's constant rate factor, 0-51.
        """
    @h264_crf.setter
    def h264_crf(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def jpeg_quality(self) -> int:
        """
        STILLS, JPEG: 1-100.
        """
    @jpeg_quality.setter
    def jpeg_quality(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def still_extension(self) -> str:
        """
        STILLS: .png, .jpg/.jpeg or .tif/.tiff.
        """
    @still_extension.setter
    def still_extension(self, arg0: str) -> None:
        ...
    @property
    def video_name(self) -> str:
        """
        VIDEO: file in frames/; '' = video.mkv / video.mp4.
        """
    @video_name.setter
    def video_name(self, arg0: str) -> None:
        ...
class FrameOutcome:
    """
    One replayed frame.
    """
    def __repr__(self) -> str:
        ...
    @property
    def attitude_used(self) -> bool:
        ...
    @property
    def filename(self) -> str:
        ...
    @property
    def image_read(self) -> bool:
        ...
    @property
    def index(self) -> int:
        ...
    @property
    def position_error_m(self) -> float | None:
        """
        Against groundtruth.csv, or None.
        """
    @property
    def read_ms(self) -> float:
        ...
    @property
    def result(self) -> LocalizationResult:
        ...
    @property
    def timestamp_ns(self) -> int:
        ...
    @property
    def warning(self) -> str:
        ...
    @property
    def yaw_error_rad(self) -> float | None:
        """
        Against groundtruth.csv, or None.
        """
class FrameRecord:
    """
    frames.csv row.
    """
    def __init__(self, timestamp_ns: typing.SupportsInt | typing.SupportsIndex = 0, filename: str = '') -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def filename(self) -> str:
        """
        Relative to DATASET/frames/; 'NAME#INDEX' names a video frame.
        """
    @filename.setter
    def filename(self, arg0: str) -> None:
        ...
    @property
    def line(self) -> int:
        """
        Its line in frames.csv (1-based; 0 when not read from a file).
        """
    @property
    def timestamp_ns(self) -> int:
        """
        Start of exposure of line 0.
        """
    @timestamp_ns.setter
    def timestamp_ns(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class GlarePsf:
    """
    Glare halo applied to every source before the readout (so the stripes cross it): (1 - halo_fraction) G + halo_fraction (M * G), M the Moffat profile (1 + r^2 / halo_width_px^2)^-halo_beta, truncated at 1/1000 of its peak and normalised.
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    def enabled(self) -> bool:
        """
        True when halo_fraction > 0.
        """
    @property
    def halo_beta(self) -> float:
        """
        Moffat tail exponent, (1, 10].
        """
    @halo_beta.setter
    def halo_beta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def halo_fraction(self) -> float:
        """
        Share of the light in the halo, [0, 1); 0 = none.
        """
    @halo_fraction.setter
    def halo_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def halo_width_px(self) -> float:
        """
        Moffat alpha, pixels, (0, 200].
        """
    @halo_width_px.setter
    def halo_width_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class GroundTruthSample:
    """
    groundtruth.csv row.
    """
    map_from_cam: Pose
    def __init__(self, timestamp_ns: typing.SupportsInt | typing.SupportsIndex = 0, map_from_cam: Pose = ...) -> None:
        ...
    @property
    def timestamp_ns(self) -> int:
        ...
    @timestamp_ns.setter
    def timestamp_ns(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ImageConic:
    """
    Symmetric 3x3 conic matrix C (x^T C x = 0 on the conic, x = (u, v, 1)), normalised: unit Frobenius norm, x^T C x < 0 inside an ellipse.
    """
    def __init__(self, C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"] = ...) -> None:
        """
        Wraps C as given; use normalize_conic() to normalise an arbitrary matrix.
        """
    def __repr__(self) -> str:
        ...
    def evaluate(self, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> float:
        """
        Algebraic value x^T C x of a pixel (< 0 inside).
        """
    @property
    def C(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        3x3 conic matrix.
        """
    @C.setter
    def C(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
class Lamp:
    """
    A ceiling lamp: a horizontal disk facing down, PWM-modulated.
    """
    id: str
    def __init__(self, id: str = '', position_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., radius_m: typing.SupportsFloat | typing.SupportsIndex = 0.0, frequency_hz: typing.SupportsFloat | typing.SupportsIndex = 0.0, duty_cycle: typing.SupportsFloat | typing.SupportsIndex = 0.5, surveyed: bool = True) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self) -> str | None:
        """
        What is wrong with the lamp, or None.
        """
    @property
    def duty_cycle(self) -> float:
        """
        Fraction of each period the lamp is on.
        """
    @duty_cycle.setter
    def duty_cycle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def frequency_hz(self) -> float:
        """
        PWM frequency.
        """
    @frequency_hz.setter
    def frequency_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Centre of the emitting disk, map frame, metres.
        """
    @position_m.setter
    def position_m(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def radius_m(self) -> float:
        """
        Disk radius, metres.
        """
    @radius_m.setter
    def radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def surveyed(self) -> bool:
        """
        leds.yaml `surveyed` (default True): the position is measured; False: a rough prior a survey may move. Localization ignores it.
        """
    @surveyed.setter
    def surveyed(self, arg0: bool) -> None:
        ...
class LampCentreObservation:
    """
    A lamp seen only as a point: its measured centre (ideal pixels), position, radius.
    """
    def __init__(self, center_px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"] = ..., lamp_position_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., lamp_radius_m: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        lamp_radius > 0: center_px is the centre of the disk's image ellipse (corrected by the solvers); 0: a point source.
        """
    def __repr__(self) -> str:
        ...
    @property
    def center_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Measured centre, ideal (undistorted) pixels.
        """
    @center_px.setter
    def center_px(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def lamp_position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Centre of the disk, map frame.
        """
    @lamp_position_m.setter
    def lamp_position_m(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def lamp_radius_m(self) -> float:
        """
        Metres; 0 for a point source.
        """
    @lamp_radius_m.setter
    def lamp_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LampCode:
    """
    A lamp's stripe code on the checked camera.
    """
    @property
    def duty_cycle(self) -> float:
        ...
    @property
    def frequency_hz(self) -> float:
        ...
    @property
    def id(self) -> str:
        ...
    @property
    def period_lines(self) -> float:
        ...
    @property
    def periods_in_view(self) -> float:
        ...
    @property
    def why(self) -> str:
        """
        Why it may not be read at all (too few periods, ...), or empty.
        """
class LampObservation:
    """
    What the solvers take per lamp: its image conic in ideal (undistorted) pixels, the matched lamp's position and radius, optionally the raw rim points.
    """
    def __init__(self, conic: ImageConic = ..., lamp_position_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., lamp_radius_m: typing.SupportsFloat | typing.SupportsIndex = 0.0, rim_points_px: typing.Any = None) -> None:
        """
        rim_points_px: N x 2 raw (distorted) pixels, optional (the refinement uses them).
        """
    def __repr__(self) -> str:
        ...
    @property
    def center_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"] | None:
        """
        A centre-only lamp's measured centre, raw pixels (the refinement then fits this point instead of rim points); None for a lamp with a conic.
        """
    @center_px.setter
    def center_px(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"] | None) -> None:
        ...
    @property
    def conic(self) -> ImageConic:
        """
        Conic in undistorted pixels (ideal camera K).
        """
    @conic.setter
    def conic(self, arg0: ImageConic) -> None:
        ...
    @property
    def lamp_position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Lamp centre, map frame.
        """
    @lamp_position_m.setter
    def lamp_position_m(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def lamp_radius_m(self) -> float:
        """
        Lamp radius, metres.
        """
    @lamp_radius_m.setter
    def lamp_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rim_points_px(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        N x 2 raw rim pixels (a copy).
        """
    @rim_points_px.setter
    def rim_points_px(self, arg1: typing.Any) -> None:
        ...
class LampRadiance:
    """
    Radiance across a lamp's face: base(rho) (1 + unevenness cos theta) + centre_gain exp(-rho^2 / 2 centre_width^2) + ring_gain exp(-(rho - ring_radius)^2 / 2 ring_width^2), base = 1 - (1 - edge_level) rho^2; rho in lamp radii. The defaults are a uniform disk.
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    def is_uniform(self) -> bool:
        """
        True for the uniform disk (the default).
        """
    @property
    def centre_gain(self) -> float:
        """
        A bright centre, >= 0.
        """
    @centre_gain.setter
    def centre_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def centre_width(self) -> float:
        """
        Lamp radii, > 0.
        """
    @centre_width.setter
    def centre_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def edge_level(self) -> float:
        """
        Base level at the rim relative to the centre, [0, 1].
        """
    @edge_level.setter
    def edge_level(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ring_gain(self) -> float:
        """
        A reflector's bright ring, >= 0.
        """
    @ring_gain.setter
    def ring_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ring_radius(self) -> float:
        """
        Lamp radii, (0, 1].
        """
    @ring_radius.setter
    def ring_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ring_width(self) -> float:
        """
        Lamp radii, > 0.
        """
    @ring_width.setter
    def ring_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def unevenness(self) -> float:
        """
        Amplitude of the angular variation, [0, 1).
        """
    @unevenness.setter
    def unevenness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LampRelative:
    """
    A lamp located relative to the camera, in the gravity frame.
    """
    @property
    def center_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Image of the lamp centre (ideal pixels).
        """
    @property
    def ok(self) -> bool:
        ...
    @property
    def p_grav_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Lamp centre minus optical centre, gravity frame, metres.
        """
    @property
    def range_m(self) -> float:
        """
        |p_grav_m|, metres.
        """
    @property
    def reason(self) -> Reason:
        ...
    @property
    def weight(self) -> float:
        ...
class LampSighting:
    """
    A lamp seen alone: the camera position at its mean readout time.
    """
    @property
    def camera_position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def lamp_id(self) -> str:
        ...
    @property
    def sigma_m(self) -> float:
        """
        Its range precision, 1 sigma.
        """
    @property
    def time_s(self) -> float:
        """
        Timestamp + the lamp's mean readout time, s.
        """
class LampSurvey:
    """
    One lamp of the survey report.
    """
    def __repr__(self) -> str:
        ...
    @property
    def code(self) -> MeasuredCode:
        ...
    @property
    def frames(self) -> list[int]:
        """
        Indices of the frames it was identified in.
        """
    @property
    def frames_used(self) -> int:
        """
        Frames it was seen fully in and used by the fit.
        """
    @property
    def has_covariance(self) -> bool:
        ...
    @property
    def id(self) -> str:
        ...
    @property
    def position_covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        3x3, m^2, from the fit.
        """
    @property
    def position_sigma_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        1 sigma per axis, metres.
        """
    @property
    def prior(self) -> Lamp:
        """
        The lamp as in the prior map.
        """
    @property
    def radius_sigma_m(self) -> float:
        ...
    @property
    def rim_points_used(self) -> int:
        ...
    @property
    def rim_rms_px(self) -> float:
        ...
    @property
    def shift_m(self) -> float:
        """
        Distance moved from the prior position.
        """
    @property
    def status(self) -> LampSurveyStatus:
        ...
    @property
    def surveyed(self) -> Lamp:
        """
        The lamp as written to the surveyed map.
        """
    @property
    def why(self) -> str:
        """
        The status in words.
        """
class LampSurveyStatus:
    """
    What the survey did with a lamp.
    
    Members:
    
      SURVEYED : fitted
    
      ANCHOR : surveyed: true without ground truth: held at the prior
    
      TOO_FEW_FRAMES : seen fully in fewer than min_frames frames: left as it was
    
      UNSEEN : never identified: left as it was
    
      FAILED : the fit left it undefined: left as it was
    """
    ANCHOR: typing.ClassVar[LampSurveyStatus]  # value = <LampSurveyStatus.ANCHOR: 1>
    FAILED: typing.ClassVar[LampSurveyStatus]  # value = <LampSurveyStatus.FAILED: 4>
    SURVEYED: typing.ClassVar[LampSurveyStatus]  # value = <LampSurveyStatus.SURVEYED: 0>
    TOO_FEW_FRAMES: typing.ClassVar[LampSurveyStatus]  # value = <LampSurveyStatus.TOO_FEW_FRAMES: 2>
    UNSEEN: typing.ClassVar[LampSurveyStatus]  # value = <LampSurveyStatus.UNSEEN: 3>
    __members__: typing.ClassVar[dict[str, LampSurveyStatus]]  # value = {'SURVEYED': <LampSurveyStatus.SURVEYED: 0>, 'ANCHOR': <LampSurveyStatus.ANCHOR: 1>, 'TOO_FEW_FRAMES': <LampSurveyStatus.TOO_FEW_FRAMES: 2>, 'UNSEEN': <LampSurveyStatus.UNSEEN: 3>, 'FAILED': <LampSurveyStatus.FAILED: 4>}
    @typing.overload
    def __eq__(self, other: LampSurveyStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: LampSurveyStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def text(self) -> str:
        """
        The status in words.
        """
    @property
    def value(self) -> int:
        ...
class LampTruth:
    """
    Ground truth of one map lamp in one rendered frame.
    """
    def __repr__(self) -> str:
        ...
    @property
    def center_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Image of the disk centre, distorted pixels.
        """
    @property
    def conic_undistorted(self) -> ImageConic:
        """
        Exact conic in ideal pixels.
        """
    @property
    def duty_cycle(self) -> float:
        ...
    @property
    def ellipse(self) -> Ellipse:
        """
        The lamp's image ellipse, distorted pixels.
        """
    @property
    def frequency_hz(self) -> float:
        ...
    @property
    def id(self) -> str:
        ...
    @property
    def in_front(self) -> bool:
        ...
    @property
    def lit_first_line(self) -> int:
        """
        First in-frame line on which the lamp's full-on light lifts a stored value by >= 0.1 of full scale above the ambient (halo included); -1 when none.
        """
    @property
    def lit_last_line(self) -> int:
        """
        Last such line; -1 when none.
        """
    @property
    def map_index(self) -> int:
        ...
    @property
    def on_border(self) -> bool:
        ...
    @property
    def phase(self) -> float:
        ...
    @property
    def radiance_angle_rad(self) -> float:
        """
        Direction of the lamp's unevenness.
        """
    @property
    def stripe_period_lines(self) -> float:
        ...
    @property
    def visible(self) -> bool:
        ...
class LedMap:
    """
    The LED map (leds.yaml). `lamps` returns a copy: assign a whole list to change it.
    """
    def __init__(self, lamps: collections.abc.Sequence[Lamp] = [], map_north_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def find(self, id: str) -> vlcloc._core.Lamp | None:
        """
        The lamp with this id (a copy), or None.
        """
    def index_of(self, id: str) -> int | None:
        """
        Index of the lamp with this id, or None.
        """
    def validate(self) -> str | None:
        """
        The first problem of the map, or None.
        """
    @property
    def lamps(self) -> list[Lamp]:
        """
        The lamps (a copy; assign a list to replace).
        """
    @lamps.setter
    def lamps(self, arg0: collections.abc.Sequence[Lamp]) -> None:
        ...
    @property
    def map_north_rad(self) -> float:
        """
        Bearing of the map's +Y axis from north, eastward +.
        """
    @map_north_rad.setter
    def map_north_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LineTimeEstimate:
    """
    Rolling-shutter line time measured on a photo of a lamp.
    """
    def __repr__(self) -> str:
        ...
    @property
    def flat_field(self) -> bool:
        """
        No lamp outline: the bands across the whole frame were read on every line's mean.
        """
    @property
    def lamps_used(self) -> int:
        ...
    @property
    def line_time_s(self) -> float:
        ...
    @property
    def ok(self) -> bool:
        """
        reason == Reason.OK
        """
    @property
    def period_lines(self) -> float:
        ...
    @property
    def periods_in_view(self) -> float:
        ...
    @property
    def reason(self) -> Reason:
        ...
    @property
    def why(self) -> str:
        """
        What the line time was read on, or why it was not.
        """
class LocalizationMethod:
    """
    The method that produced a pose.
    
    Members:
    
      NONE
    
      PATENT
    
      TWO_LAMP_GRAVITY
    
      MULTI_LAMP_GRAVITY
    
      ONE_LAMP_COMPASS
    
      PNP_NO_ATTITUDE
    
      MIXED_CONICS_CENTRES
    
      PNP_CENTRES
    
      UP2P_CENTRES
    """
    MIXED_CONICS_CENTRES: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.MIXED_CONICS_CENTRES: 6>
    MULTI_LAMP_GRAVITY: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.MULTI_LAMP_GRAVITY: 3>
    NONE: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.NONE: 0>
    ONE_LAMP_COMPASS: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.ONE_LAMP_COMPASS: 4>
    PATENT: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.PATENT: 1>
    PNP_CENTRES: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.PNP_CENTRES: 7>
    PNP_NO_ATTITUDE: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.PNP_NO_ATTITUDE: 5>
    TWO_LAMP_GRAVITY: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.TWO_LAMP_GRAVITY: 2>
    UP2P_CENTRES: typing.ClassVar[LocalizationMethod]  # value = <LocalizationMethod.UP2P_CENTRES: 8>
    __members__: typing.ClassVar[dict[str, LocalizationMethod]]  # value = {'NONE': <LocalizationMethod.NONE: 0>, 'PATENT': <LocalizationMethod.PATENT: 1>, 'TWO_LAMP_GRAVITY': <LocalizationMethod.TWO_LAMP_GRAVITY: 2>, 'MULTI_LAMP_GRAVITY': <LocalizationMethod.MULTI_LAMP_GRAVITY: 3>, 'ONE_LAMP_COMPASS': <LocalizationMethod.ONE_LAMP_COMPASS: 4>, 'PNP_NO_ATTITUDE': <LocalizationMethod.PNP_NO_ATTITUDE: 5>, 'MIXED_CONICS_CENTRES': <LocalizationMethod.MIXED_CONICS_CENTRES: 6>, 'PNP_CENTRES': <LocalizationMethod.PNP_CENTRES: 7>, 'UP2P_CENTRES': <LocalizationMethod.UP2P_CENTRES: 8>}
    @typing.overload
    def __eq__(self, other: LocalizationMethod) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: LocalizationMethod) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def text(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class LocalizationResult:
    """
    One frame's pose, or why there is none (reason, why). Never raises per frame.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def centre_lamps_used(self) -> int:
        """
        Of lamp_ids, the lamps used by their centre only (no usable conic).
        """
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        6x6 over (x, y, z, rot x, rot y, rot z), map frame, rotation on the left.
        """
    @property
    def decode(self) -> DecodeResult:
        """
        What the decoder saw.
        """
    @property
    def decode_ms(self) -> float:
        ...
    @property
    def lamp_ids(self) -> list[str]:
        ...
    @property
    def lamps_detected(self) -> int:
        ...
    @property
    def lamps_matched(self) -> int:
        ...
    @property
    def map_from_cam(self) -> Pose:
        """
        Camera-to-map pose (valid when ok).
        """
    @property
    def method(self) -> LocalizationMethod:
        ...
    @property
    def ok(self) -> bool:
        ...
    @property
    def position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Optical centre in the map frame (map_from_cam.t).
        """
    @property
    def position_sigma_m(self) -> float:
        ...
    @property
    def quaternion(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        q_map_cam as [w, x, y, z].
        """
    @property
    def readout_motion(self) -> ReadoutMotion:
        """
        The camera's motion over the readout the solution used (ReadoutMotion).
        """
    @property
    def reason(self) -> Reason:
        ...
    @property
    def refined(self) -> bool:
        ...
    @property
    def refinement_cost(self) -> float:
        """
        The refinement's final cost (the closed form's where it was kept), 0 without refinement.
        """
    @property
    def residual_px(self) -> float:
        ...
    @property
    def solve_ms(self) -> float:
        ...
    @property
    def timestamp_ns(self) -> int:
        ...
    @property
    def why(self) -> str:
        """
        What happened, in one line (also on success).
        """
class Localizer:
    """
    Per-frame localizer: decode, choose the solver by what is in view, refine. localize() is thread-safe and releases the GIL.
    """
    def __init__(self, camera: Camera, map: LedMap, options: LocalizerOptions = ...) -> None:
        """
        Raises ValueError for an invalid camera or map.
        """
    def localize(self, image: typing.Any, timestamp_ns: typing.SupportsInt | typing.SupportsIndex = 0, q_enu_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"] | None = None, track: LocalizerTrack = None, sensor_rotation: vlcloc._core.ReadoutMotion | None = None) -> LocalizationResult:
        """
        Pose of one frame. image: numpy H x W (x C), uint8/uint16; q_enu_cam: angle sensor R_enu_cam as [w, x, y, z] or None; track: a LocalizerTrack to track lamps between frames; sensor_rotation: the sensor's rotation over the readout (readout_rotation_from_imu) or None.
        """
    @property
    def camera(self) -> Camera:
        ...
    @property
    def map(self) -> LedMap:
        ...
    @property
    def options(self) -> LocalizerOptions:
        ...
class LocalizerOptions:
    """
    Options of the Localizer (nested option structs).
    """
    decoder: DecoderOptions
    exact: ExactOptions
    patent: PatentOptions
    refinement: RefinementOptions
    solver: SolverChoice
    use_border_lamps: bool
    use_tracking: bool
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def acceleration_sigma_mps2(self) -> float:
        ...
    @acceleration_sigma_mps2.setter
    def acceleration_sigma_mps2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def carry_tilt_offset(self) -> bool:
        """
        Carry the angle sensor's tilt offset, measured by refined frames with 2+ lamps and gravity, along the track while its rotation is gyro grade (docs/localizer.md, 'Tilt offset').
        """
    @carry_tilt_offset.setter
    def carry_tilt_offset(self, arg0: bool) -> None:
        ...
    @property
    def carry_yaw_offset(self) -> bool:
        """
        Carry the compass's yaw offset, measured by frames with 2+ lamps, along the track.
        """
    @carry_yaw_offset.setter
    def carry_yaw_offset(self, arg0: bool) -> None:
        ...
    @property
    def full_search_every(self) -> int:
        ...
    @full_search_every.setter
    def full_search_every(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity_sigma_rad(self) -> float:
        ...
    @gravity_sigma_rad.setter
    def gravity_sigma_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_lamps_to_fit_velocity(self) -> int:
        """
        Lamps (with a usable conic) from which a frame fits its velocity, the previous frame's as the prior; 0: always held.
        """
    @min_lamps_to_fit_velocity.setter
    def min_lamps_to_fit_velocity(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def motion_significance(self) -> float:
        """
        Chi-square (3 dof) tail probability for using the track's rotation rate (without the sensor).
        """
    @motion_significance.setter
    def motion_significance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def new_track_velocity_sigma_mps(self) -> float:
        ...
    @new_track_velocity_sigma_mps.setter
    def new_track_velocity_sigma_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def per_line_motion(self) -> bool:
        """
        The time model: each lamp seen from the pose at its lines' time (False: one pose).
        """
    @per_line_motion.setter
    def per_line_motion(self, arg0: bool) -> None:
        ...
    @property
    def tilt_offset_drift_rad_per_sqrt_s(self) -> float:
        """
        The carried tilt offset's uncertainty grows by this times sqrt(its age in s), per axis.
        """
    @tilt_offset_drift_rad_per_sqrt_s.setter
    def tilt_offset_drift_rad_per_sqrt_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def track_max_gap_s(self) -> float:
        """
        The track's velocity only from poses at most this far apart in turn (and from this frame).
        """
    @track_max_gap_s.setter
    def track_max_gap_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_offset_drift_rad_per_sqrt_s(self) -> float:
        """
        The carried offset's uncertainty grows by this times sqrt(its age in s).
        """
    @yaw_offset_drift_rad_per_sqrt_s.setter
    def yaw_offset_drift_rad_per_sqrt_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_sigma_rad(self) -> float:
        ...
    @yaw_sigma_rad.setter
    def yaw_sigma_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LocalizerTrack:
    """
    Tracking state of one camera stream (owned by the caller; one per stream).
    """
    def __init__(self) -> None:
        ...
    def reset(self) -> None:
        """
        Forgets the previous frame.
        """
    @property
    def frames_since_full_search(self) -> int:
        ...
    @frames_since_full_search.setter
    def frames_since_full_search(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def previous(self) -> vlcloc._core.DecodeResult | None:
        """
        The previous frame's DecodeResult, or None.
        """
    @property
    def sightings(self) -> list[LampSighting]:
        """
        The last frame's lamps seen one by one (the velocity across frames).
        """
    @property
    def yaw_offset(self) -> vlcloc._core.YawOffset | None:
        """
        The compass's yaw offset carried along the track (YawOffset), or None.
        """
class MeasuredCode:
    """
    A lamp's code as the camera reads it, over its detections.
    """
    @property
    def detections(self) -> int:
        ...
    @property
    def duty_mean(self) -> float:
        ...
    @property
    def duty_std(self) -> float:
        ...
    @property
    def frequency_mean_hz(self) -> float:
        ...
    @property
    def frequency_std_hz(self) -> float:
        ...
class P3pOptions:
    """
    Options of solve_p3p_centres.
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def bias_rounds(self) -> int:
        """
        Rounds of the ellipse-centre correction.
        """
    @bias_rounds.setter
    def bias_rounds(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def gn_iterations(self) -> int:
        ...
    @gn_iterations.setter
    def gn_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_triples(self) -> int:
        ...
    @max_triples.setter
    def max_triples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_threshold_px(self) -> float:
        """
        n >= 4: a centre missing a hypothesis by more than this (ideal px) is not its inlier.
        """
    @outlier_threshold_px.setter
    def outlier_threshold_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PatentAngles:
    """
    The patent's angles: tilt (optical axis from the vertical), AZIMUTH and ROLL as the Android angle sensor reports them; pitch kept so the attitude round-trips. Radians.
    """
    def __init__(self, tilt_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0, azimuth_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0, roll_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0, pitch_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def azimuth_rad(self) -> float:
        ...
    @azimuth_rad.setter
    def azimuth_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pitch_rad(self) -> float:
        ...
    @pitch_rad.setter
    def pitch_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roll_rad(self) -> float:
        ...
    @roll_rad.setter
    def roll_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tilt_rad(self) -> float:
        ...
    @tilt_rad.setter
    def tilt_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PatentLampObservation:
    """
    One lamp as the patent's step S1 delivers it.
    """
    def __init__(self, ellipse_center_px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"] = ..., semi_major_px: typing.SupportsFloat | typing.SupportsIndex = 0.0, lamp_position_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ...) -> None:
        ...
    @property
    def ellipse_center_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Ellipse centre (undistorted px).
        """
    @ellipse_center_px.setter
    def ellipse_center_px(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def lamp_position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Lamp (x, y, z) in the map.
        """
    @lamp_position_m.setter
    def lamp_position_m(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def semi_major_px(self) -> float:
        """
        Semi-major axis a, pixels.
        """
    @semi_major_px.setter
    def semi_major_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PatentOptions:
    """
    Readings of the patent's ambiguous steps.
    """
    roll_convention: PatentRollConvention
    z_pairing: PatentZPairing
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def snap_when_circles_miss(self) -> bool:
        """
        Use the circles' closest approach when they miss (not in the text).
        """
    @snap_when_circles_miss.setter
    def snap_when_circles_miss(self, arg0: bool) -> None:
        ...
class PatentProblem:
    """
    Inputs of the patent's two-LED solver.
    """
    def __init__(self, lamps: typing.Annotated[collections.abc.Sequence[PatentLampObservation], "FixedSize(2)"], lamp_radius_m: typing.SupportsFloat | typing.SupportsIndex, focal_px: typing.SupportsFloat | typing.SupportsIndex, principal_point_px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"] = ..., angles: PatentAngles = ..., map_north_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        lamps: a pair of PatentLampObservation.
        """
    @property
    def angles(self) -> PatentAngles:
        """
        tilt, AZIMUTH, ROLL.
        """
    @angles.setter
    def angles(self, arg0: PatentAngles) -> None:
        ...
    @property
    def focal_px(self) -> float:
        """
        f, pixels.
        """
    @focal_px.setter
    def focal_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lamp_radius_m(self) -> float:
        """
        r, metres.
        """
    @lamp_radius_m.setter
    def lamp_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lamps(self) -> typing.Annotated[list[PatentLampObservation], "FixedSize(2)"]:
        """
        The two lamps (a copy; assign a pair to replace).
        """
    @lamps.setter
    def lamps(self, arg0: typing.Annotated[collections.abc.Sequence[PatentLampObservation], "FixedSize(2)"]) -> None:
        ...
    @property
    def map_north_rad(self) -> float:
        """
        Angle 3.
        """
    @map_north_rad.setter
    def map_north_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def principal_point_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        The patent's image centre.
        """
    @principal_point_px.setter
    def principal_point_px(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
class PatentRollConvention:
    """
    Which ROLL the side rule of S3.5 reads.
    
    Members:
    
      LEGACY_ORIENTATION_SENSOR : ROLL = -getOrientation roll (the reading that works)
    
      GET_ORIENTATION : getOrientation's roll taken literally
    """
    GET_ORIENTATION: typing.ClassVar[PatentRollConvention]  # value = <PatentRollConvention.GET_ORIENTATION: 1>
    LEGACY_ORIENTATION_SENSOR: typing.ClassVar[PatentRollConvention]  # value = <PatentRollConvention.LEGACY_ORIENTATION_SENSOR: 0>
    __members__: typing.ClassVar[dict[str, PatentRollConvention]]  # value = {'LEGACY_ORIENTATION_SENSOR': <PatentRollConvention.LEGACY_ORIENTATION_SENSOR: 0>, 'GET_ORIENTATION': <PatentRollConvention.GET_ORIENTATION: 1>}
    @typing.overload
    def __eq__(self, other: PatentRollConvention) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PatentRollConvention) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PatentSolution:
    """
    Result of solve_two_led_patent, with the patent's intermediates.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def Z_m(self) -> float:
        """
        Depth of the camera below the lamp plane.
        """
    @property
    def angle4_rad(self) -> float:
        ...
    @property
    def azimuth_minus_angle4_rad(self) -> float:
        ...
    @property
    def chosen_pair(self) -> typing.Annotated[list[int], "FixedSize(2)"]:
        ...
    @property
    def circle_radius_m(self) -> typing.Annotated[list[float], "FixedSize(2)"]:
        ...
    @property
    def circles_missed(self) -> bool:
        ...
    @property
    def h_px(self) -> typing.Annotated[list[float], "FixedSize(4)"]:
        """
        h11, h12, h21, h22.
        """
    @property
    def intersections(self) -> typing.Annotated[list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]], "FixedSize(2)"]:
        ...
    @property
    def left_index(self) -> int:
        ...
    @property
    def ok(self) -> bool:
        """
        reason == Reason.OK
        """
    @property
    def picked(self) -> int:
        ...
    @property
    def position_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Camera optical centre, map frame.
        """
    @property
    def reason(self) -> Reason:
        ...
    @property
    def why(self) -> str:
        """
        The decision or the failure, in words.
        """
    @property
    def z_candidates_m(self) -> typing.Annotated[list[float], "FixedSize(4)"]:
        """
        Z1..Z4, below the lamp plane.
        """
class PatentZPairing:
    """
    Which pairs of Z candidates S2.3 compares.
    
    Members:
    
      ALL_PAIRS : all six pairs (the text read literally)
    
      CROSS_LAMPS : only pairs with one value of each lamp
    """
    ALL_PAIRS: typing.ClassVar[PatentZPairing]  # value = <PatentZPairing.ALL_PAIRS: 0>
    CROSS_LAMPS: typing.ClassVar[PatentZPairing]  # value = <PatentZPairing.CROSS_LAMPS: 1>
    __members__: typing.ClassVar[dict[str, PatentZPairing]]  # value = {'ALL_PAIRS': <PatentZPairing.ALL_PAIRS: 0>, 'CROSS_LAMPS': <PatentZPairing.CROSS_LAMPS: 1>}
    @typing.overload
    def __eq__(self, other: PatentZPairing) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PatentZPairing) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PnpOptions:
    """
    Options of solve_pnp_lamps.
    """
    exact: ExactOptions
    refine: bool
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def gn_iterations(self) -> int:
        ...
    @gn_iterations.setter
    def gn_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def outer_iterations(self) -> int:
        ...
    @outer_iterations.setter
    def outer_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class Pose:
    """
    A rigid transform a_from_b; as a camera pose, camera-to-map: a camera-frame point X_c is at R @ X_c + t in the map frame, t is the optical centre. a_from_b @ b_from_c = a_from_c. quaternion() is numpy [w, x, y, z].
    """
    @staticmethod
    def from_quaternion(q_wxyz: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], t: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> Pose:
        """
        Pose from q_map_cam as [w, x, y, z] (normalised) and the optical centre.
        """
    def __init__(self, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"] = ..., t: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ...) -> None:
        """
        R: 3x3 rotation R_map_cam; t: optical centre in the map frame, metres.
        """
    def __matmul__(self, arg0: Pose) -> Pose:
        """
        Composition: a_from_b @ b_from_c = a_from_c.
        """
    def __repr__(self) -> str:
        ...
    def inverse(self) -> Pose:
        """
        The inverse transform: cam_from_map of a map_from_cam.
        """
    def quaternion(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        q_map_cam as numpy [w, x, y, z] (unit).
        """
    def to_camera(self, X_map: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Map point -> camera frame: R^T (X - t).
        """
    def to_map(self, X_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Camera point -> map frame: R X + t.
        """
    @property
    def R(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        3x3 rotation R_map_cam.
        """
    @R.setter
    def R(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def t(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Optical centre in the map frame, metres.
        """
    @t.setter
    def t(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class Readout:
    """
    Which way the rolling shutter reads the sensor.
    
    Members:
    
      ROWS : line k is image row k (top to bottom)
    
      COLUMNS : line k is image column k (left to right)
    """
    COLUMNS: typing.ClassVar[Readout]  # value = <Readout.COLUMNS: 1>
    ROWS: typing.ClassVar[Readout]  # value = <Readout.ROWS: 0>
    __members__: typing.ClassVar[dict[str, Readout]]  # value = {'ROWS': <Readout.ROWS: 0>, 'COLUMNS': <Readout.COLUMNS: 1>}
    @typing.overload
    def __eq__(self, other: Readout) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Readout) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ReadoutMotion:
    """
    The camera's motion over one frame's readout relative to its pose at the timestamp: R(tau) = R(0) rotation_at(tau), t(tau) = t(0) + velocity_mps tau (docs/localizer.md, Time model).
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    def __repr__(self) -> str:
        ...
    def rotation_at(self, tau_s: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        R_cam(0)_cam(tau) as a 3x3 matrix.
        """
    def still(self) -> bool:
        """
        True when the frame is one pose (no rotation, no velocity).
        """
    def valid(self) -> bool:
        """
        False for NaN/Inf or non-increasing sample times.
        """
    @property
    def angular_velocity_rad_s(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Camera-frame rotation rate used when there are no rotation samples.
        """
    @angular_velocity_rad_s.setter
    def angular_velocity_rad_s(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def fit_velocity(self) -> bool:
        """
        True: velocity_mps and velocity_covariance are a prior and refine_pose fits the velocity; false: the velocity is measured and held.
        """
    @fit_velocity.setter
    def fit_velocity(self, arg0: bool) -> None:
        ...
    @property
    def rotation(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]]:
        """
        R_cam(0)_cam(tau) at rotation_tau_s, each [w, x, y, z] (slerped between, held beyond).
        """
    @rotation.setter
    def rotation(self, arg1: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]]) -> None:
        ...
    @property
    def rotation_tau_s(self) -> list[float]:
        """
        Sample times (s after the timestamp, increasing) of the relative rotation.
        """
    @rotation_tau_s.setter
    def rotation_tau_s(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def source(self) -> str:
        """
        Where the rotation and velocity came from.
        """
    @source.setter
    def source(self, arg0: str) -> None:
        ...
    @property
    def velocity_covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        3x3, (m/s)^2.
        """
    @velocity_covariance.setter
    def velocity_covariance(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def velocity_mps(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Optical centre's velocity, map frame.
        """
    @velocity_mps.setter
    def velocity_mps(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class ReadoutRotationOptions:
    """
    How readout_rotation_from_imu treats the imu.csv rows.
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def max_jitter_rad(self) -> float:
        """
        Above this per-row jitter a constant rate is fitted instead of interpolating.
        """
    @max_jitter_rad.setter
    def max_jitter_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rate_significance(self) -> float:
        """
        Chi-square (3 dof) tail probability for using the fitted rate.
        """
    @rate_significance.setter
    def rate_significance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Reason:
    """
    Why a per-frame computation carries no value (Reason.OK when it does). `reason.text` is the phrase the C++ library prints.
    
    Members:
    
      OK
    
      INVALID_INPUT : NaN/Inf, non-positive radius or focal length, ...
    
      DEGENERATE_GEOMETRY : lamps coincide, conic is not an ellipse, camera in the lamp plane
    
      NO_INTERSECTION : the patent's two circles do not meet
    
      AMBIGUOUS : a decision the method cannot make
    
      NOT_ENOUGH_LAMPS : fewer lamps in view than the method needs
    
      NO_ATTITUDE : the method needs gravity/compass and none was given
    
      NO_LAMP : no lamp found in the frame
    
      UNKNOWN_LAMP : lamps found but none matched the map
    
      OUTLIER : the solution failed a consistency check
    
      NOT_CONVERGED : an iterative method did not converge
    
      UNAVAILABLE : the component was not built (e.g. no Ceres)
    
      REJECTED : a refinement that did not improve the start was rejected
    """
    AMBIGUOUS: typing.ClassVar[Reason]  # value = <Reason.AMBIGUOUS: 4>
    DEGENERATE_GEOMETRY: typing.ClassVar[Reason]  # value = <Reason.DEGENERATE_GEOMETRY: 2>
    INVALID_INPUT: typing.ClassVar[Reason]  # value = <Reason.INVALID_INPUT: 1>
    NOT_CONVERGED: typing.ClassVar[Reason]  # value = <Reason.NOT_CONVERGED: 10>
    NOT_ENOUGH_LAMPS: typing.ClassVar[Reason]  # value = <Reason.NOT_ENOUGH_LAMPS: 5>
    NO_ATTITUDE: typing.ClassVar[Reason]  # value = <Reason.NO_ATTITUDE: 6>
    NO_INTERSECTION: typing.ClassVar[Reason]  # value = <Reason.NO_INTERSECTION: 3>
    NO_LAMP: typing.ClassVar[Reason]  # value = <Reason.NO_LAMP: 7>
    OK: typing.ClassVar[Reason]  # value = <Reason.OK: 0>
    OUTLIER: typing.ClassVar[Reason]  # value = <Reason.OUTLIER: 9>
    REJECTED: typing.ClassVar[Reason]  # value = <Reason.REJECTED: 12>
    UNAVAILABLE: typing.ClassVar[Reason]  # value = <Reason.UNAVAILABLE: 11>
    UNKNOWN_LAMP: typing.ClassVar[Reason]  # value = <Reason.UNKNOWN_LAMP: 8>
    __members__: typing.ClassVar[dict[str, Reason]]  # value = {'OK': <Reason.OK: 0>, 'INVALID_INPUT': <Reason.INVALID_INPUT: 1>, 'DEGENERATE_GEOMETRY': <Reason.DEGENERATE_GEOMETRY: 2>, 'NO_INTERSECTION': <Reason.NO_INTERSECTION: 3>, 'AMBIGUOUS': <Reason.AMBIGUOUS: 4>, 'NOT_ENOUGH_LAMPS': <Reason.NOT_ENOUGH_LAMPS: 5>, 'NO_ATTITUDE': <Reason.NO_ATTITUDE: 6>, 'NO_LAMP': <Reason.NO_LAMP: 7>, 'UNKNOWN_LAMP': <Reason.UNKNOWN_LAMP: 8>, 'OUTLIER': <Reason.OUTLIER: 9>, 'NOT_CONVERGED': <Reason.NOT_CONVERGED: 10>, 'UNAVAILABLE': <Reason.UNAVAILABLE: 11>, 'REJECTED': <Reason.REJECTED: 12>}
    @typing.overload
    def __eq__(self, other: Reason) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Reason) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def text(self) -> str:
        """
        The reason in words, e.g. 'no lamp in view'.
        """
    @property
    def value(self) -> int:
        ...
class RefinementBackend:
    """
    Which solver minimises the refinement's objective.
    
    Members:
    
      DENSE : Hand-written Levenberg-Marquardt, analytic Jacobians (default).
    
      CERES : ceres::Solve on the same residuals (reference); only when built with Ceres, else the result is UNAVAILABLE.
    """
    CERES: typing.ClassVar[RefinementBackend]  # value = <RefinementBackend.CERES: 1>
    DENSE: typing.ClassVar[RefinementBackend]  # value = <RefinementBackend.DENSE: 0>
    __members__: typing.ClassVar[dict[str, RefinementBackend]]  # value = {'DENSE': <RefinementBackend.DENSE: 0>, 'CERES': <RefinementBackend.CERES: 1>}
    @typing.overload
    def __eq__(self, other: RefinementBackend) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: RefinementBackend) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class RefinementOptions:
    """
    Options of refine_pose.
    """
    backend: RefinementBackend
    closed_form_start: bool
    estimate_covariance: bool
    use_yaw_prior: bool
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def center_sigma_px(self) -> float:
        """
        1 sigma of a centre-only lamp's measured centre, per axis, raw pixels.
        """
    @center_sigma_px.setter
    def center_sigma_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fit_velocity(self) -> bool:
        """
        With a motion whose fit_velocity is set: the velocity is fitted with the pose (dense backend).
        """
    @fit_velocity.setter
    def fit_velocity(self, arg0: bool) -> None:
        ...
    @property
    def function_tolerance(self) -> float:
        """
        Stop when a step lowers the cost by less than this fraction of it.
        """
    @function_tolerance.setter
    def function_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def huber_px(self) -> float:
        ...
    @huber_px.setter
    def huber_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        ...
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_rms_px(self) -> float:
        ...
    @max_rms_px.setter
    def max_rms_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_rim_points_per_lamp(self) -> int:
        ...
    @min_rim_points_per_lamp.setter
    def min_rim_points_per_lamp(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def parameter_tolerance(self) -> float:
        """
        Stop when the step is shorter than this times (|t| + this).
        """
    @parameter_tolerance.setter
    def parameter_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prior_bound_probability(self) -> float:
        """
        Rate at which correct refinements are rejected by the chi-square test of the refined attitude against the sensor (sensor error as stated).
        """
    @prior_bound_probability.setter
    def prior_bound_probability(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rim_sigma_px(self) -> float:
        ...
    @rim_sigma_px.setter
    def rim_sigma_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class RefinementResult:
    """
    Result of refine_pose.
    """
    def __repr__(self) -> str:
        ...
    @property
    def centres_used(self) -> int:
        """
        Centre-only lamps (a point residual each).
        """
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        6x6 over (x, y, z, rot x, rot y, rot z), map frame, rotation on the left.
        """
    @property
    def final_cost(self) -> float:
        ...
    @property
    def has_covariance(self) -> bool:
        ...
    @property
    def initial_cost(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def map_from_cam(self) -> Pose:
        ...
    @property
    def ok(self) -> bool:
        ...
    @property
    def reason(self) -> Reason:
        ...
    @property
    def rim_points_used(self) -> int:
        ...
    @property
    def rms_px(self) -> float:
        ...
    @property
    def velocity_covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        3x3, (m/s)^2.
        """
    @property
    def velocity_fitted(self) -> bool:
        ...
    @property
    def velocity_mps(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        The velocity within the frame, map frame: fitted, or the motion's.
        """
    @property
    def why(self) -> str:
        ...
class RejectedBlob:
    """
    A bright blob that was not reported as a lamp.
    """
    def __repr__(self) -> str:
        ...
    @property
    def center_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def size_px(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Bounding box (width, height).
        """
    @property
    def why(self) -> str:
        ...
class RenderOptions:
    """
    How render_frame draws a frame (docs/simulator.md).
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def ambient(self) -> float:
        ...
    @ambient.setter
    def ambient(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def bit_depth(self) -> int:
        """
        8 or 16.
        """
    @bit_depth.setter
    def bit_depth(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def blur_sigma_px(self) -> float:
        ...
    @blur_sigma_px.setter
    def blur_sigma_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def channels(self) -> int:
        """
        1 (grey) or 3 (BGR).
        """
    @channels.setter
    def channels(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def distractors(self) -> list[Distractor]:
        """
        List of Distractor (a copy; assign to replace).
        """
    @distractors.setter
    def distractors(self, arg0: collections.abc.Sequence[Distractor]) -> None:
        ...
    @property
    def exposure_s(self) -> float:
        ...
    @exposure_s.setter
    def exposure_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def full_well_electrons(self) -> float:
        ...
    @full_well_electrons.setter
    def full_well_electrons(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain(self) -> float:
        ...
    @gain.setter
    def gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def glare(self) -> GlarePsf:
        """
        GlarePsf around every source (a copy; assign to replace).
        """
    @glare.setter
    def glare(self, arg0: GlarePsf) -> None:
        ...
    @property
    def isp_blur_sigma_px(self) -> float:
        ...
    @isp_blur_sigma_px.setter
    def isp_blur_sigma_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lamp_brightness(self) -> float:
        ...
    @lamp_brightness.setter
    def lamp_brightness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def phase_seed(self) -> int:
        ...
    @phase_seed.setter
    def phase_seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def radiance(self) -> LampRadiance:
        """
        LampRadiance of each map lamp's face (a copy; assign to replace).
        """
    @radiance.setter
    def radiance(self, arg0: LampRadiance) -> None:
        ...
    @property
    def read_noise(self) -> float:
        ...
    @read_noise.setter
    def read_noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def response(self) -> CameraResponse:
        """
        CameraResponse (a copy; assign to replace).
        """
    @response.setter
    def response(self, arg0: CameraResponse) -> None:
        ...
    @property
    def supersample(self) -> int:
        ...
    @supersample.setter
    def supersample(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class RenderedFrame:
    """
    A rendered frame and the truth of every map lamp in it.
    """
    def __repr__(self) -> str:
        ...
    @property
    def image(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        The image as numpy (H x W or H x W x 3, uint8/uint16), a view that keeps this frame alive.
        """
    @property
    def lamps(self) -> list:
        """
        One LampTruth per map lamp, in map order.
        """
class ReplayOptions:
    """
    Options of replay_dataset.
    """
    keep_decodes: bool
    localizer: LocalizerOptions
    def __init__(self, localizer: LocalizerOptions = ..., threads: typing.SupportsInt | typing.SupportsIndex = 0, keep_decodes: bool = False, progress: typing.Any = None, warm_up_frames: typing.SupportsInt | typing.SupportsIndex = 4, block_frames: typing.SupportsInt | typing.SupportsIndex = 60) -> None:
        """
        threads: 0 = all cores; progress(done, total) is called (serialised) from worker threads.
        """
    @property
    def block_frames(self) -> int:
        """
        Frames one worker replays with one track (full searches every localizer.full_search_every frames inside it); 0: the whole dataset, one thread.
        """
    @block_frames.setter
    def block_frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def progress(self) -> bool:
        """
        Set a callable progress(done, total) or None; reads back whether one is set.
        """
    @progress.setter
    def progress(self, arg1: typing.Any) -> None:
        ...
    @property
    def threads(self) -> int:
        ...
    @threads.setter
    def threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_up_frames(self) -> int:
        """
        Each block's track first runs on the previous block's last N frames (results dropped).
        """
    @warm_up_frames.setter
    def warm_up_frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ReplayResult:
    """
    Per-frame outcomes (frames) plus numpy columns and the summary. Frames that were not localized have ok False, position 0 and quaternion [1, 0, 0, 0]; errors that are not available are 0 with has_error False.
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def frames(self) -> list:
        """
        List of FrameOutcome, in frame order.
        """
    @property
    def has_error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, 1]"]:
        """
        bool [N]: an error against the truth is available.
        """
    @property
    def ok(self) -> typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, 1]"]:
        """
        bool [N]: the frame was localized.
        """
    @property
    def position_errors_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        float [N] position error against the truth, metres (0 where has_error is False).
        """
    @property
    def positions_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        N x 3 optical centres (0 where not ok).
        """
    @property
    def quaternions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 4]"]:
        """
        N x 4 q_map_cam [w, x, y, z] ([1, 0, 0, 0] where not ok).
        """
    @property
    def reasons(self) -> list[Reason]:
        """
        List of Reason, one per frame.
        """
    @property
    def summary(self) -> ReplaySummary:
        ...
    @property
    def timestamps_ns(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        """
        int64 [N].
        """
    @property
    def yaw_errors_rad(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        float [N] yaw error, radians (0 where has_error is False).
        """
class ReplaySummary:
    """
    Coverage, accuracy against the truth, speed.
    """
    def __repr__(self) -> str:
        ...
    def __str__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The summary as a dict (nested dicts for the error stats).
        """
    @property
    def coverage(self) -> float:
        ...
    @property
    def coverage_2plus(self) -> float:
        ...
    @property
    def decode_s(self) -> float:
        ...
    @property
    def frames(self) -> int:
        ...
    @property
    def frames_per_s(self) -> float:
        ...
    @property
    def frames_with_2plus_lamps(self) -> int:
        ...
    @property
    def has_groundtruth(self) -> bool:
        ...
    @property
    def localized(self) -> int:
        ...
    @property
    def localized_with_2plus_lamps(self) -> int:
        ...
    @property
    def position_error_m(self) -> ErrorStats:
        ...
    @property
    def read_s(self) -> float:
        ...
    @property
    def solve_s(self) -> float:
        ...
    @property
    def solver(self) -> str:
        ...
    @property
    def threads(self) -> int:
        ...
    @property
    def unreadable_images(self) -> int:
        ...
    @property
    def wall_s(self) -> float:
        ...
    @property
    def yaw_error_deg(self) -> ErrorStats:
        ...
class SimulationScene:
    """
    A scene vlcloc_simulate runs (docs/simulator.md).
    """
    attitude_noise: AttitudeNoise
    camera: Camera
    leds: LedMap
    name: str
    render: RenderOptions
    trajectory: Trajectory
    write_imu: bool
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    def __repr__(self) -> str:
        ...
    @property
    def frame_rate_hz(self) -> float:
        ...
    @frame_rate_hz.setter
    def frame_rate_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def frames(self) -> int:
        """
        0: the default count.
        """
    @frames.setter
    def frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def image_format(self) -> str:
        """
        'png' (default) or 'jpeg' frame files.
        """
    @image_format.setter
    def image_format(self, arg1: str) -> None:
        ...
    @property
    def imu_rate_hz(self) -> float:
        ...
    @imu_rate_hz.setter
    def imu_rate_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def jpeg_quality(self) -> int:
        """
        JPEG quality, [1, 100].
        """
    @jpeg_quality.setter
    def jpeg_quality(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def start_time_s(self) -> float:
        ...
    @start_time_s.setter
    def start_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SimulationSummary:
    """
    What simulate_dataset wrote.
    """
    def __repr__(self) -> str:
        ...
    @property
    def frames(self) -> int:
        ...
    @property
    def frames_without_lamp(self) -> int:
        ...
    @property
    def imu_samples(self) -> int:
        ...
    @property
    def mean_lamps_visible(self) -> float:
        ...
class SolverChoice:
    """
    Which solver family the Localizer uses.
    
    Members:
    
      PATENT : the patent's closed form; orientation from the sensor
    
      EXACT : the exact gravity-aware closed forms
    
      REFINED : exact, then the Ceres refinement (exact without Ceres)
    """
    EXACT: typing.ClassVar[SolverChoice]  # value = <SolverChoice.EXACT: 1>
    PATENT: typing.ClassVar[SolverChoice]  # value = <SolverChoice.PATENT: 0>
    REFINED: typing.ClassVar[SolverChoice]  # value = <SolverChoice.REFINED: 2>
    __members__: typing.ClassVar[dict[str, SolverChoice]]  # value = {'PATENT': <SolverChoice.PATENT: 0>, 'EXACT': <SolverChoice.EXACT: 1>, 'REFINED': <SolverChoice.REFINED: 2>}
    @typing.overload
    def __eq__(self, other: SolverChoice) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SolverChoice) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class StripeCode:
    """
    A lamp's stripe code in lines, with the tolerances the map allows it.
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    def __repr__(self) -> str:
        ...
    @property
    def duty(self) -> float:
        ...
    @duty.setter
    def duty(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duty_tolerance(self) -> float:
        ...
    @duty_tolerance.setter
    def duty_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period_lines(self) -> float:
        ...
    @period_lines.setter
    def period_lines(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period_tolerance_lines(self) -> float:
        ...
    @period_tolerance_lines.setter
    def period_tolerance_lines(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class StripeDecoder:
    """
    Finds the PWM lamps in a rolling-shutter frame and matches them to the map. Immutable; decode()/track() release the GIL and may run from several threads at once.
    """
    def __init__(self, camera: Camera, map: LedMap, options: DecoderOptions = ...) -> None:
        """
        Raises ValueError for an invalid camera or map.
        """
    def decode(self, image: typing.Any) -> DecodeResult:
        """
        Full-frame search on a numpy image (H x W or H x W x C BGR/BGRA, uint8 or uint16). No copy when the pixels of each row are packed (any row stride); otherwise one C-contiguous copy.
        """
    def track(self, image: typing.Any, previous: DecodeResult) -> DecodeResult:
        """
        Searches around the previous frame's lamps; full-frame search when one is lost.
        """
    @property
    def camera(self) -> Camera:
        ...
    @property
    def map(self) -> LedMap:
        ...
    @property
    def options(self) -> DecoderOptions:
        ...
class StripeFit:
    """
    Square-wave fit of one line profile.
    """
    def __repr__(self) -> str:
        ...
    @property
    def amplitude(self) -> float:
        ...
    @property
    def blur_sigma_lines(self) -> float:
        ...
    @property
    def blur_sigma_se_lines(self) -> float:
        ...
    @property
    def duty(self) -> float:
        ...
    @property
    def duty_sigma(self) -> float:
        """
        Standard error of duty.
        """
    @property
    def exposure_lines(self) -> float:
        ...
    @property
    def offset(self) -> float:
        ...
    @property
    def ok(self) -> bool:
        """
        reason == Reason.OK
        """
    @property
    def period_duty_correlation(self) -> float:
        ...
    @property
    def period_lines(self) -> float:
        ...
    @property
    def period_sigma_lines(self) -> float:
        """
        Standard error of period_lines.
        """
    @property
    def phase(self) -> float:
        ...
    @property
    def r2(self) -> float:
        ...
    @property
    def reason(self) -> Reason:
        """
        OK; INVALID_INPUT, DEGENERATE_GEOMETRY (nothing periodic) or NOT_CONVERGED.
        """
    @property
    def why(self) -> str:
        """
        The failure in words (empty when ok).
        """
class StripeHypothesis:
    """
    Outcome of test_stripe_hypothesis.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def distance(self) -> float:
        """
        sqrt(max(0, cost under the code - free cost) / residual variance): about the Mahalanobis distance of the free estimate from the code (1 = at the tolerance).
        """
    @property
    def fit(self) -> StripeFit:
        """
        The profile fitted under the code.
        """
    @property
    def free_fit(self) -> vlcloc._core.StripeFit | None:
        """
        A deeper free minimum than `fitted` found from the code's solution (the distance is measured from it), else None.
        """
    @property
    def ok(self) -> bool:
        """
        reason == Reason.OK
        """
    @property
    def reason(self) -> Reason:
        """
        OK, INVALID_INPUT or NOT_CONVERGED.
        """
    @property
    def why(self) -> str:
        """
        The failure in words (empty when ok).
        """
class SurveyOptions:
    """
    Options of survey (docs/survey.md).
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def huber_px(self) -> float:
        """
        Huber threshold on a rim point's distance, pixels.
        """
    @huber_px.setter
    def huber_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ignore_groundtruth(self) -> bool:
        """
        Fit the poses even when groundtruth.csv is present.
        """
    @ignore_groundtruth.setter
    def ignore_groundtruth(self, arg0: bool) -> None:
        ...
    @property
    def localizer(self) -> LocalizerOptions:
        """
        Decoding and the starting poses; its gravity/yaw sigmas weight the angle sensor's priors.
        """
    @localizer.setter
    def localizer(self, arg0: LocalizerOptions) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        ...
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_frames(self) -> int:
        """
        Frames a lamp must be seen fully in to be surveyed.
        """
    @min_frames.setter
    def min_frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_rim_points(self) -> int:
        """
        A detection with fewer rim points is not used.
        """
    @min_rim_points.setter
    def min_rim_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def prior_position_sigma_m(self) -> float:
        """
        1 sigma of each coordinate of the prior map's positions, metres.
        """
    @prior_position_sigma_m.setter
    def prior_position_sigma_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prior_radius_sigma(self) -> float:
        """
        1 sigma of the prior radius, relative.
        """
    @prior_radius_sigma.setter
    def prior_radius_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rim_sigma_px(self) -> float:
        """
        1 sigma of a rim point per axis, raw pixels.
        """
    @rim_sigma_px.setter
    def rim_sigma_px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threads(self) -> int:
        """
        Decoding threads; 0 = all cores.
        """
    @threads.setter
    def threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class SurveyResult:
    """
    The surveyed map and the report.
    """
    def __repr__(self) -> str:
        ...
    def report_json(self, dataset: Dataset) -> str:
        """
        The JSON report vlcloc_survey --report writes.
        """
    def summary_text(self) -> str:
        """
        One line per lamp, as vlcloc_survey prints.
        """
    def write_plot(self, path: str) -> None:
        """
        PNG from above: prior, surveyed, 1 sigma, camera path.
        """
    @property
    def decode_s(self) -> float:
        ...
    @property
    def fit_s(self) -> float:
        ...
    @property
    def frames(self) -> int:
        ...
    @property
    def frames_used(self) -> int:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def lamps(self) -> list[LampSurvey]:
        """
        One LampSurvey per map lamp, in map order.
        """
    @property
    def map(self) -> LedMap:
        """
        The surveyed map (save_led_map writes it as leds.yaml).
        """
    @property
    def ok(self) -> bool:
        ...
    @property
    def poses(self) -> list[vlcloc._core.Pose | None]:
        """
        Per frame: the pose used (ground truth or fitted), or None.
        """
    @property
    def reason(self) -> Reason:
        ...
    @property
    def rim_rms_px(self) -> float:
        ...
    @property
    def used_groundtruth(self) -> bool:
        ...
    @property
    def why(self) -> str:
        ...
class ToneCurve:
    """
    How a frame's stored values relate to the light (DecoderOptions.tone_curve).
    
    Members:
    
      AUTO : colour frames UNKNOWN (cameras store colour display-encoded), grey LINEAR
    
      LINEAR : stored value proportional to the light (raw, machine-vision output)
    
      UNKNOWN : some monotone curve of the light (a gamma, an S-curve, tone mapping)
    """
    AUTO: typing.ClassVar[ToneCurve]  # value = <ToneCurve.AUTO: 0>
    LINEAR: typing.ClassVar[ToneCurve]  # value = <ToneCurve.LINEAR: 1>
    UNKNOWN: typing.ClassVar[ToneCurve]  # value = <ToneCurve.UNKNOWN: 2>
    __members__: typing.ClassVar[dict[str, ToneCurve]]  # value = {'AUTO': <ToneCurve.AUTO: 0>, 'LINEAR': <ToneCurve.LINEAR: 1>, 'UNKNOWN': <ToneCurve.UNKNOWN: 2>}
    @typing.overload
    def __eq__(self, other: ToneCurve) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ToneCurve) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Trajectory:
    """
    The simulated camera's path (static poses or a walk).
    """
    class Kind:
        """
        Members:
        
          STATIC
        
          WALK
        """
        STATIC: typing.ClassVar[Trajectory.Kind]  # value = <Kind.STATIC: 0>
        WALK: typing.ClassVar[Trajectory.Kind]  # value = <Kind.WALK: 1>
        __members__: typing.ClassVar[dict[str, Trajectory.Kind]]  # value = {'STATIC': <Kind.STATIC: 0>, 'WALK': <Kind.WALK: 1>}
        @typing.overload
        def __eq__(self, other: Trajectory.Kind) -> bool:
            ...
        @typing.overload
        def __eq__(self, other: typing.Any) -> bool:
            ...
        def __getstate__(self) -> int:
            ...
        def __hash__(self) -> int:
            ...
        def __index__(self) -> int:
            ...
        def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __int__(self) -> int:
            ...
        @typing.overload
        def __ne__(self, other: Trajectory.Kind) -> bool:
            ...
        @typing.overload
        def __ne__(self, other: typing.Any) -> bool:
            ...
        def __repr__(self) -> str:
            ...
        def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __str__(self) -> str:
            ...
        @property
        def name(self) -> str:
            ...
        @property
        def value(self) -> int:
            ...
    kind: Trajectory.Kind
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def frames_per_pose(self) -> int:
        ...
    @frames_per_pose.setter
    def frames_per_pose(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_tilt_rad(self) -> float:
        ...
    @max_tilt_rad.setter
    def max_tilt_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def poses(self) -> list[Pose]:
        """
        List of Pose (a copy; assign to replace).
        """
    @poses.setter
    def poses(self, arg0: collections.abc.Sequence[Pose]) -> None:
        ...
    @property
    def speed_mps(self) -> float:
        ...
    @speed_mps.setter
    def speed_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sway_period_s(self) -> float:
        ...
    @sway_period_s.setter
    def sway_period_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def waypoints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        N x 3 walk polyline.
        """
    @waypoints.setter
    def waypoints(self, arg1: typing.Any) -> None:
        ...
class Up2pOptions:
    """
    Options of solve_up2p_centres.
    """
    def __init__(self, **kwargs) -> None:
        """
        Every field may be given as a keyword argument; the others keep their defaults.
        """
    @property
    def bias_rounds(self) -> int:
        """
        Rounds of the ellipse-centre correction.
        """
    @bias_rounds.setter
    def bias_rounds(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_compass_disagreement_rad(self) -> float:
        """
        0 = no compass check.
        """
    @max_compass_disagreement_rad.setter
    def max_compass_disagreement_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class VideoCodec:
    """
    Video codec and container of VideoWriter / convert_dataset.
    
    Members:
    
      FFV1 : FFV1 in .mkv, lossless
    
      H264 : H.264 (libx264, preset medium, at an x264 CRF) in .mp4, lossy
    """
    FFV1: typing.ClassVar[VideoCodec]  # value = <VideoCodec.FFV1: 0>
    H264: typing.ClassVar[VideoCodec]  # value = <VideoCodec.H264: 1>
    __members__: typing.ClassVar[dict[str, VideoCodec]]  # value = {'FFV1': <VideoCodec.FFV1: 0>, 'H264': <VideoCodec.H264: 1>}
    @typing.overload
    def __eq__(self, other: VideoCodec) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: VideoCodec) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class VideoReader:
    """
    Reads a video's frames in order (never seeks). read() -> numpy BGR uint8, or grey (grey=True); None at the end.
    """
    def __init__(self, path: str, grey: bool = False) -> None:
        ...
    def read(self) -> typing.Any:
        """
        The next frame, or None at the end of the stream.
        """
    def skip_to(self, index: typing.SupportsInt | typing.SupportsIndex) -> bool:
        """
        Decodes forward until next_index == index; False when the stream ends or index is behind.
        """
    @property
    def frame_count_estimate(self) -> int:
        """
        The container's frame count as FFmpeg estimates it (0: unknown).
        """
    @property
    def next_index(self) -> int:
        """
        Index of the frame read() returns next.
        """
    @property
    def path(self) -> str:
        ...
class VideoWriter:
    """
    Writes 8-bit frames (grey or BGR) of one size into one video file.
    """
    def __enter__(self) -> VideoWriter:
        ...
    def __exit__(self, *args) -> None:
        ...
    def __init__(self, path: str, codec: VideoCodec, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, colour: bool, fps: typing.SupportsFloat | typing.SupportsIndex = 30.0, h264_crf: typing.SupportsInt | typing.SupportsIndex = 12) -> None:
        """
        h264_crf: x264's constant rate factor for H264, 0-51, lower keeps more (DEFAULT_H264_CRF).
        """
    def close(self) -> None:
        """
        Flushes and closes the file.
        """
    def write(self, frame: typing.Any) -> None:
        """
        Appends a frame (uint8, HxW or HxWx3). Raises DatasetError for another size or layout.
        """
    @property
    def frames_written(self) -> int:
        ...
class YawOffset:
    """
    The compass's yaw offset: the lamps' yaw minus the angle sensor's.
    """
    @property
    def offset_rad(self) -> float:
        ...
    @property
    def timestamp_ns(self) -> int:
        ...
    @property
    def variance_rad2(self) -> float:
        ...
def android_orientation(R_enu_dev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> AndroidOrientation:
    """
    getOrientation's angles of the device attitude R_enu_dev.
    """
def attitude_from_patent_angles(angles: PatentAngles, mount: DeviceMounting = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    R_enu_cam from the patent's angles (inverse of the above).
    """
def bearing_enu(d_enu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> float:
    """
    Bearing of a horizontal ENU direction, clockwise from north, in [0, 2 pi).
    """
def built_with_ceres() -> bool:
    """
    Whether vlcloc was built with Ceres (the refinement's CERES backend, the survey's fits).
    """
def centre_reprojection_residual_px(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], map_from_cam: Pose, observations: collections.abc.Sequence) -> float:
    """
    RMS miss (ideal px) of the predicted centres (the model of lamp_image_center_px); inf if none can be evaluated.
    """
def check_codes(camera: Camera, leds: LedMap, options: CodeCheckOptions = ...) -> CodeCheckResult:
    """
    Which pairs of the map's codes the decoder confuses on this camera at options.min_radius_px, rendered and decoded. Releases the GIL.
    """
def code_distance(a: Lamp, b: Lamp, decoder: DecoderOptions = ...) -> float:
    """
    The decoder's tolerance distance between two lamps' codes.
    """
def conic_from_ellipse(ellipse: Ellipse) -> ImageConic:
    """
    Ellipse -> normalised conic.
    """
def conic_reprojection_residual_px(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], map_from_cam: Pose, observation: LampObservation) -> float:
    """
    RMS distance (px) of the predicted disk rim to the observed conic (inf when it cannot be evaluated).
    """
def convert_dataset(in_dir: str, out_dir: str, encoding: FrameEncoding) -> None:
    """
    Rewrites a dataset's frames as other stills or one video (frames.csv rows NAME#k); out_dir may be in_dir. Raises DatasetError.
    """
def deg_to_rad(deg: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Degrees -> radians.
    """
def disk_image_conic(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], map_from_cam: Pose, disk_center_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], radius_m: typing.SupportsFloat | typing.SupportsIndex) -> vlcloc._core.ImageConic | None:
    """
    Exact image conic of a horizontal disk seen by an ideal pinhole camera K at pose map_from_cam; None when the camera lies in the disk's plane.
    """
def distort_normalized(distortion: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[8, 1]"], xn: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
    """
    Applies OpenCV's distortion (8 coefficients) to a normalised point.
    """
def draw_decode_overlay(image: typing.Any, result: DecodeResult) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    BGR uint8 picture of what the decoder saw (H x W x 3).
    """
def ellipse_from_conic(conic: ImageConic) -> vlcloc._core.Ellipse | None:
    """
    Conic -> Ellipse, or None when the conic is not a real ellipse.
    """
def enu_from_android(orientation: AndroidOrientation) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    R_enu_dev = Rz(-azimuth) Rx(-pitch) Ry(roll).
    """
def enu_from_map(map_north_rad: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    R_enu_map = Rz(-map_north): the map's +Y points at bearing map_north (eastward positive).
    """
def error_stats(values: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> ErrorStats:
    """
    count/median/p90/max/rmse of a list of errors.
    """
def estimate_line_time_s(image: typing.Any, lamp_frequency_hz: typing.SupportsFloat | typing.SupportsIndex, readout: Readout = ..., exposure_s: typing.SupportsFloat | typing.SupportsIndex = 0.0, options: DecoderOptions = ...) -> LineTimeEstimate:
    """
    line_time_s = 1 / (frequency * stripe period in lines), from the best modulated blob.
    """
def fit_conic_direct(points: typing.Any) -> vlcloc._core.ImageConic | None:
    """
    Direct least-squares ellipse fit (Fitzgibbon/Halir-Flusser) to N >= 5 pixels (N x 2); None when no ellipse fits.
    """
def fit_stripe_profile(profile: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], first_line: typing.SupportsFloat | typing.SupportsIndex = 0.0, exposure_lines: typing.SupportsFloat | typing.SupportsIndex = 0.0, clip_level: typing.SupportsFloat | typing.SupportsIndex = 0.0, blur_sigma_lines: typing.SupportsFloat | typing.SupportsIndex = 0.0, off_level: typing.SupportsFloat | typing.SupportsIndex = -1.0, blur_prior_sigma_lines: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> StripeFit:
    """
    Fits a box-smoothed square wave to a line profile (exposure_lines <= 0: fitted too; off_level >= 0: the lamp's off level as a prior on the offset).
    """
def glare_halo_profile(glare: GlarePsf, r_px: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The normalised, truncated halo profile at distance r_px (sums to 1 over the pixel grid).
    """
def glare_halo_radius_px(glare: GlarePsf) -> int:
    """
    Radius of the truncated halo kernel, pixels (0 when the halo is off).
    """
def groundtruth_at(dataset: Dataset, t_ns: typing.SupportsInt | typing.SupportsIndex) -> vlcloc._core.Pose | None:
    """
    The ground-truth pose within 1 ms of t_ns, or None.
    """
def interpolate_attitude(samples: collections.abc.Sequence[AttitudeSample], t_ns: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"] | None:
    """
    Slerped R_enu_cam [w, x, y, z] at t_ns, or None outside the samples.
    """
def lamp_image_center_px(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], map_from_cam: Pose, lamp_position_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], radius_m: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"] | None:
    """
    Centre of a horizontal disk's image ellipse (ideal px); the centre's own image for radius 0; None when the disk is not wholly in front of the camera.
    """
def lamp_radiance(radiance: LampRadiance, rho: typing.SupportsFloat | typing.SupportsIndex, theta_rad: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Relative radiance L(rho, theta) of the pattern (theta relative to the lamp's own angle).
    """
def load_camera(path: str) -> Camera:
    """
    Reads a camera calibration. Raises DatasetError.
    """
def load_camera_file(path: str) -> CameraFile:
    """
    Reads an OpenCV, ROS or Kalibr calibration (+ rolling-shutter keys). Raises DatasetError.
    """
def load_led_map(path: str) -> LedMap:
    """
    Reads leds.yaml. Raises DatasetError.
    """
def load_simulation_scene(path: str) -> SimulationScene:
    """
    Reads a scene YAML file (DatasetError names file, line and field).
    """
def localize_lamps(camera: Camera, map: LedMap, decoded: DecodeResult, q_enu_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"] | None = None, options: LocalizerOptions = ...) -> LocalizationResult:
    """
    Solves a pose from an already decoded frame. q_enu_cam: the angle sensor's R_enu_cam as [w, x, y, z].
    """
def locate_lamp_gravity(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], conic: ImageConic, R_grav_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], radius_m: typing.SupportsFloat | typing.SupportsIndex) -> LampRelative:
    """
    Locates one lamp from its conic given the camera's tilt (R_grav_cam).
    """
def map_from_enu(map_north_rad: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    R_map_enu = Rz(map_north).
    """
def normalize_conic(M: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> vlcloc._core.ImageConic | None:
    """
    Symmetrises and normalises a conic matrix; None for a zero or non-finite matrix.
    """
def normalized_to_pixel(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], xn: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
    """
    Normalised point -> pixel (K applied to [x y 1]), no distortion.
    """
def parse_solver_choice(name: str) -> vlcloc._core.SolverChoice | None:
    """
    'patent', 'exact', 'refined' -> SolverChoice; None otherwise.
    """
def parse_video_frame_name(filename: str) -> tuple[str, int] | None:
    """
    'NAME#INDEX' -> (NAME, INDEX); a still image's name -> None.
    """
def patent_angles_from_attitude(R_enu_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], mount: DeviceMounting = ...) -> PatentAngles:
    """
    The patent's angles of a camera attitude R_enu_cam.
    """
def pixel_to_normalized(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
    """
    Pixel -> normalised point (K^-1), no distortion.
    """
def polar(conic: ImageConic, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Polar line C x of a pixel (homogeneous 3-vector).
    """
def pole(conic: ImageConic, line: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"] | None:
    """
    Pole (pixel) of a homogeneous line w.r.t. the conic: C^-1 l; None at infinity or for a singular C.
    """
def pose_crlb(camera: Camera, lamp_positions: typing.Any, lamp_radius_m: typing.SupportsFloat | typing.SupportsIndex, truth: Pose, rim_points_per_lamp: typing.SupportsInt | typing.SupportsIndex, rim_sigma_px: typing.SupportsFloat | typing.SupportsIndex, prior: vlcloc._core.AttitudeMeasurement | None = None) -> CrlbResult:
    """
    Cramer-Rao bound for rim points at equal angles on each lamp (lamp_positions N x 3).
    """
def pwm_on_fraction(c0: typing.SupportsFloat | typing.SupportsIndex, width_cycles: typing.SupportsFloat | typing.SupportsIndex, duty: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Fraction of the window [c0, c0 + width] (PWM cycles) during which the square wave is on.
    """
def rad_to_deg(rad: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Radians -> degrees.
    """
def read_dataset(dir: str) -> Dataset:
    """
    Reads and checks a dataset folder's index. Raises DatasetError.
    """
def read_image(path: str, grey: bool = False) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Reads a still (PNG, JPEG, TIFF) as stored (8/16-bit, grey/BGR/BGRA) into numpy; grey=True: one channel (colour through the decoder's BGR2GRAY). Raises DatasetError.
    """
def readout_duration_s(camera: Camera) -> float:
    """
    Seconds from line 0's exposure start to the last line's.
    """
def readout_rotation_from_imu(imu: collections.abc.Sequence[...], frame_timestamp_ns: typing.SupportsInt | typing.SupportsIndex, readout_duration_s: typing.SupportsFloat | typing.SupportsIndex, options: ReadoutRotationOptions = ...) -> vlcloc._core.ReadoutMotion | None:
    """
    The angle sensor's rotation over a frame's readout from imu.csv rows (AttitudeSample list), interpolated, never extrapolated; None when the rows do not bracket the readout.
    """
def readout_time_s(camera: Camera, px: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> float:
    """
    Seconds from the frame's timestamp to the start of exposure of raw pixel px's line.
    """
def refine_pose(camera: Camera, lamps: collections.abc.Sequence, start: Pose, attitude: vlcloc._core.AttitudeMeasurement | None = None, options: RefinementOptions = ..., motion: vlcloc._core.ReadoutMotion | None = None) -> RefinementResult:
    """
    Maximum-likelihood refinement over the lamps' rim points with the angle sensor as a prior (attitude=None: no prior). motion: a ReadoutMotion (each rim point fitted with the pose at its line's time; the result is the pose at the frame's timestamp) or None. Releases the GIL.
    """
def refinement_backend_available(backend: RefinementBackend) -> bool:
    """
    Whether refine_pose can use this backend: DENSE always, CERES when vlcloc was built with Ceres.
    """
def render_frame(camera: Camera, leds: LedMap, map_from_cam: Pose, frame_time_s: typing.SupportsFloat | typing.SupportsIndex = 0.0, options: RenderOptions = ..., seed: typing.SupportsInt | typing.SupportsIndex = 0) -> RenderedFrame:
    """
    Renders one rolling-shutter frame with exact ground truth. Deterministic by seed; releases the GIL. Raises ValueError for an invalid camera, map or options.
    """
@typing.overload
def replay_dataset(dataset: Dataset, options: ReplayOptions = ...) -> ReplayResult:
    """
    Replays every frame of a Dataset through the Localizer (in parallel, results in frame order). Releases the GIL.
    """
@typing.overload
def replay_dataset(dataset: str, options: ReplayOptions = ...) -> ReplayResult:
    """
    Reads the dataset folder (DatasetError for broken configuration) and replays it.
    """
def rot_x(angle_rad: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation matrix about x.
    """
def rot_y(angle_rad: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation matrix about y.
    """
def rot_z(angle_rad: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation matrix about z.
    """
def sampson_distance(conic: ImageConic, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> float:
    """
    Signed Sampson distance of a pixel to the conic, pixels (negative inside).
    """
def sampson_distances(conic: ImageConic, points: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Sampson distances of N x 2 pixels to the conic (N floats).
    """
def save_camera(camera: Camera, path: str) -> None:
    """
    Writes OpenCV FileStorage YAML.
    """
def save_led_map(map: LedMap, path: str) -> None:
    """
    Writes leds.yaml.
    """
def scene_frame_count(scene: SimulationScene) -> int:
    """
    Number of frames the scene renders.
    """
def simulate_dataset(scene: SimulationScene, out_dir: str, seed: typing.SupportsInt | typing.SupportsIndex = 0, frames_override: typing.SupportsInt | typing.SupportsIndex = 0, progress: typing.Any = None) -> SimulationSummary:
    """
    Writes a dataset folder (+ truth.csv). progress(done, total) is called after each frame. Releases the GIL.
    """
def simulation_preset(name: str) -> SimulationScene:
    """
    A built-in scene (ValueError for an unknown name).
    """
def simulation_preset_description(name: str) -> str:
    """
    One line saying what the preset renders (ValueError for an unknown name).
    """
def simulation_preset_names() -> list[str]:
    """
    Names of the built-in scenes.
    """
def solve_multi_lamp_gravity(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], observations: collections.abc.Sequence, attitude: AttitudeMeasurement, options: ExactOptions = ...) -> ExactSolution:
    """
    Exact pose from N lamps + gravity with outlier rejection (n = 1 falls back to the compass).
    """
def solve_one_lamp_compass(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], observations: collections.abc.Sequence, attitude: AttitudeMeasurement, options: ExactOptions = ...) -> ExactSolution:
    """
    Pose from one lamp + gravity + the compass yaw (a list of one observation).
    """
def solve_p3p_centres(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], observations: collections.abc.Sequence, options: P3pOptions = ...) -> CentreSolution:
    """
    6-DoF pose from >= 3 lamp centres, no attitude: every pose with its error (AMBIGUOUS: three centres fit several).
    """
def solve_pnp_lamps(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], observations: collections.abc.Sequence, options: PnpOptions = ...) -> ExactSolution:
    """
    6-DoF pose from >= 2 lamps' conics without an angle sensor.
    """
def solve_two_lamp_exact(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], observations: collections.abc.Sequence, attitude: AttitudeMeasurement, options: ExactOptions = ...) -> ExactSolution:
    """
    Exact pose from two lamps + gravity (yaw from the lamps, no mirror ambiguity); INVALID_INPUT unless exactly two observations are given.
    """
@typing.overload
def solve_two_led_patent(problem: PatentProblem, options: PatentOptions = ...) -> PatentSolution:
    """
    The closed-form two-LED + angle-sensor solver of patent CN111812585B as its text states it.
    """
@typing.overload
def solve_two_led_patent(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], observations: collections.abc.Sequence, attitude: AttitudeMeasurement, map_north_rad: typing.SupportsFloat | typing.SupportsIndex = 0.0, options: PatentOptions = ...) -> PatentSolution:
    """
    The patent's solver on two lamps' conics and the sensor's attitude (it builds the PatentProblem).
    """
def solve_up2p_centres(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], observations: collections.abc.Sequence, attitude: AttitudeMeasurement, options: Up2pOptions = ...) -> CentreSolution:
    """
    Pose from two lamp centres + gravity (upright two-point); the compass picks between two solutions.
    """
def summary_text(summary: ReplaySummary) -> str:
    """
    The summary as the text vlcloc_replay prints.
    """
@typing.overload
def survey(dataset: Dataset, options: SurveyOptions = ...) -> SurveyResult:
    """
    Surveys a Dataset's lamps, its leds.yaml as the prior map: returns the surveyed map (`.map`) and the report (`.lamps`, `.report_json(dataset)`). Raises DatasetError without ground truth and fewer than two anchors. Releases the GIL.
    """
@typing.overload
def survey(dataset: str, options: SurveyOptions = ...) -> SurveyResult:
    """
    Reads the dataset folder and surveys it.
    """
def survey_available() -> bool:
    """
    Whether the survey's fits (Ceres) were built.
    """
def test_stripe_hypothesis(profile: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], first_line: typing.SupportsFloat | typing.SupportsIndex, exposure_lines: typing.SupportsFloat | typing.SupportsIndex, clip_level: typing.SupportsFloat | typing.SupportsIndex, off_level: typing.SupportsFloat | typing.SupportsIndex, blur_sigma_lines: typing.SupportsFloat | typing.SupportsIndex, blur_prior_sigma_lines: typing.SupportsFloat | typing.SupportsIndex, fitted: StripeFit, code: StripeCode) -> StripeHypothesis:
    """
    Likelihood-ratio test of "these stripes are the lamp of `code`": the profile is fitted again with the code's period and duty as Gaussian priors of its tolerances (the same exposure, clip, offset prior and blur prior as the free fit `fitted`; blur_prior_sigma_lines 0 when the blur was held fixed) and compared with the free fit. The decoder's ID test when stripe_id_test is on.
    """
def trajectory_pose(trajectory: Trajectory, frame_rate_hz: typing.SupportsFloat | typing.SupportsIndex, t_s: typing.SupportsFloat | typing.SupportsIndex) -> Pose:
    """
    Pose of the camera at t_s seconds since the first frame.
    """
def tum_line(timestamp_ns: typing.SupportsInt | typing.SupportsIndex, map_from_cam: Pose) -> str:
    """
    One TUM line 'timestamp_s x y z qx qy qz qw\\n'.
    """
def up_in_camera(R_map_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Map +z (up) in the camera frame.
    """
def vanishing_line(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], n_cam: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Vanishing line K^-T n of planes with normal n_cam (camera frame).
    """
def version() -> str:
    """
    The C++ library's version, 'MAJOR.MINOR.PATCH'.
    """
def video_codec_available(codec: VideoCodec) -> bool:
    """
    Whether VideoWriter can write `codec` in this build (H264 needs vlcloc built with libavcodec).
    """
def video_frame_name(video: str, index: typing.SupportsInt | typing.SupportsIndex) -> str:
    """
    (NAME, INDEX) -> 'NAME#INDEX'.
    """
def vignetting_factor(response: CameraResponse, q: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    V at normalised distance q (1 = the farthest image corner) from the principal point.
    """
def wrap_2pi(angle_rad: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Wraps an angle to [0, 2 pi).
    """
def wrap_pi(angle_rad: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Wraps an angle to (-pi, pi].
    """
def write_dataset_index(dir: str, dataset: Dataset) -> None:
    """
    Writes camera.yaml, leds.yaml and the CSV files.
    """
def write_error_plot(path: str, result: ReplayResult, dataset: Dataset) -> None:
    """
    PNG with the position error over time and the trajectory from above.
    """
def write_frame_table_csv(path: str, result: ReplayResult) -> None:
    """
    One row per frame.
    """
def write_image(path: str, image: typing.Any, jpeg_quality: typing.SupportsInt | typing.SupportsIndex = 95) -> None:
    """
    Writes a still by the extension: .png, .jpg/.jpeg (8-bit, grey or BGR), .tif/.tiff. Raises DatasetError.
    """
def write_png(path: str, image: typing.Any) -> None:
    """
    Writes a numpy image (uint8/uint16, 1/3/4 channels) as PNG.
    """
def write_report_json(path: str, result: ReplayResult, dataset: Dataset) -> None:
    """
    The replay report as JSON.
    """
def write_tum_trajectory(path: str, result: ReplayResult) -> None:
    """
    TUM trajectory of the localized frames.
    """
DEFAULT_H264_CRF: int = 12
PI: float = 3.141592653589793
__version__: str = '0.1.0'
