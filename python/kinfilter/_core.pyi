"""
kinfilter C++ core: skeleton profiles, body model, analytic IK, Algorithm 1, capture and the peers.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BodyModel', 'BodyRoster', 'Capture', 'CaptureError', 'CaptureOptions', 'CaptureStats', 'ClavicleReference', 'CollisionConfig', 'DepthImage', 'DepthIntrinsics', 'DeviceInfo', 'FilterConfig', 'FollowerJoint', 'Frame', 'GirdleReference', 'HeightSource', 'HeightSums', 'HoltConfig', 'HoltFilter', 'Interpolation', 'JointFlag', 'KeraalFileSkeletonSource', 'Limb', 'LimbJoints', 'LimbLimits', 'MirrorGroups', 'MultiFilter', 'MultiFilterConfig', 'NiteSkeletonSource', 'OneEuroConfig', 'OneEuroFilter', 'PERFORMER_FILE_VERSION', 'Performer', 'PlacedShape', 'Placement', 'Pose', 'PoseFilter', 'RecordingInfo', 'SelfCollision', 'SensorType', 'Skeleton', 'SkeletonProfile', 'SkeletonSource', 'SmootherConfig', 'StandInConfig', 'StandInMode', 'StreamInfo', 'TrunkReferences', 'TrustConfig', 'VideoMode', 'add_height_estimates', 'bone_names', 'built_with_openni2', 'contini_ratios', 'depth_intrinsics', 'frame_times_ns', 'height_range_m', 'interpolation_delay_frames', 'joint_angle_names', 'limb_names', 'list_devices', 'load_openni2', 'load_performer', 'max_coordinate_m', 'mirror_groups', 'observed_bone_lengths', 'openni2_library_path', 'profile', 'profile_names', 'read_keraal_kinect_table', 'record', 'recording_info', 'segment_names']
class Limb:
    """
    The four two-bone chains, in the core's limb order (limb_names()).
    
    Members:
    
      arm_left
    
      arm_right
    
      leg_left
    
      leg_right
    """
    __members__: typing.ClassVar[dict[str, Limb]]
    arm_left: typing.ClassVar[Limb]
    arm_right: typing.ClassVar[Limb]
    leg_left: typing.ClassVar[Limb]
    leg_right: typing.ClassVar[Limb]
    @typing.overload
    def __eq__(self, other: Limb) -> bool:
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
    def __ne__(self, other: Limb) -> bool:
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
class LimbJoints:
    """
    Joint indices of one chain: root, middle, end.
    """
    @property
    def end(self) -> int:
        ...
    @property
    def middle(self) -> int:
        ...
    @property
    def root(self) -> int:
        ...
class FollowerJoint:
    """
    A joint moving rigidly with the segment base -> anchor.
    """
    @property
    def anchor(self) -> int:
        ...
    @property
    def base(self) -> int:
        ...
    @property
    def joint(self) -> int:
        ...
class SkeletonProfile:
    """
    A tracker's joint layout and roles.
    """
    def __repr__(self) -> str:
        ...
    def joint_index(self, joint_name: str) -> int:
        """
        Index of a joint by name; KeyError naming the joint and profile if unknown.
        """
    @property
    def bones(self) -> list[typing.Annotated[list[int], "FixedSize(2)"]]:
        """
        Every bone of the skeleton as [parent, child] joint indices: a tree over all
        the joints rooted at the pelvis, spine, clavicles, hands, feet and face included.
        """
    @property
    def confidence_levels(self) -> list[float]:
        ...
    @property
    def followers(self) -> list[FollowerJoint]:
        ...
    @property
    def head(self) -> int:
        ...
    @property
    def joint_count(self) -> int:
        ...
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def limbs(self) -> typing.Annotated[list[LimbJoints], "FixedSize(4)"]:
        ...
    @property
    def modelled_bones(self) -> typing.Annotated[list[typing.Annotated[list[int], "FixedSize(2)"]], "FixedSize(8)"]:
        """
        The joints at the two ends of each modelled bone, by bone index
        (bone_names()): [root, middle], then [middle, end] of each limb.
        """
    @property
    def name(self) -> str:
        ...
    @property
    def neck(self) -> int:
        ...
    @property
    def pelvis(self) -> int:
        ...
class LimbLimits:
    """
    Joint-angle limits of one two-bone chain (radians).
    """
    def elevation_allowed(self, plane_rad: typing.SupportsFloat | typing.SupportsIndex, elevation_rad: typing.SupportsFloat | typing.SupportsIndex) -> bool:
        """
        True when a direction (plane of elevation, elevation; rad) is allowed: at most
        max_elevation_at its plane, or within the margin on the sphere of a meridian allowed whole.
        """
    def max_elevation_at(self, plane_rad: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Largest allowed elevation (rad, margin included) in a plane of elevation (rad).
        """
    def max_rotation_at(self, elevation_rad: typing.SupportsFloat | typing.SupportsIndex, flexion_rad: typing.SupportsFloat | typing.SupportsIndex, internal: bool) -> float:
        """
        Largest allowed internal (internal=True) or external rotation (rad) at an elevation
        and flexion (rad), margin and widening included; pi where the rotation is free.
        """
    @property
    def margin_rad(self) -> float:
        ...
    @property
    def max_elevation_rad(self) -> list[tuple[float, float]]:
        ...
    @property
    def max_external_rotation_rad(self) -> float:
        ...
    @property
    def max_flexion_rad(self) -> float:
        ...
    @property
    def max_internal_rotation_rad(self) -> float:
        ...
    @property
    def rotation_max_elevation_rad(self) -> float:
        ...
    @property
    def rotation_min_flexion_rad(self) -> float:
        ...
    @property
    def rotation_taper_rad(self) -> float:
        ...
class ClavicleReference:
    """
    A shoulder's learned place: its offset from the neck in the trunk frame.
    """
    @property
    def offset_m(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        """
        [x, y, z] from the neck, metres: the hips' right, the trunk's up, forward
        """
    @property
    def weight(self) -> float:
        """
        the trust of the frames averaged so far (0: unlearned)
        """
class GirdleReference:
    """
    The shoulders' learned distance from the pelvis.
    """
    @property
    def shoulders_from_pelvis_m(self) -> float:
        ...
    @property
    def weight(self) -> float:
        """
        the weight of the frames averaged so far (0: unlearned)
        """
class TrunkReferences:
    """
    The trunk's references the clavicle and neck tests learn (a performer's).
    """
    @property
    def clavicles(self) -> typing.Annotated[list[ClavicleReference], "FixedSize(2)"]:
        """
        by arm: left, right
        """
    @property
    def girdle(self) -> GirdleReference:
        ...
class BodyModel:
    """
    Bone lengths (m) and joint limits of the performer.
    """
    max_bone_length_m: typing.ClassVar[float] = 1.5
    min_bone_length_m: typing.ClassVar[float] = 0.02
    @staticmethod
    def from_height(height_m: typing.SupportsFloat | typing.SupportsIndex) -> BodyModel:
        """
        Contini's bone lengths for a standing height in metres, default limits.
        """
    @staticmethod
    def from_lengths(bone_lengths_m: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(8)"]) -> BodyModel:
        """
        Default limits with these bone lengths (metres, in bone_names() order).
        """
    def limits(self, limb: Limb) -> LimbLimits:
        """
        Limits of a limb (a Limb, or its index): arm_limits or leg_limits. IndexError for
        an index that names no limb.
        """
    def with_trunk_references(self, references: TrunkReferences) -> BodyModel:
        """
        This model with the trunk references each stream starts from.
        """
    @property
    def arm_limits(self) -> LimbLimits:
        ...
    @property
    def bone_lengths_m(self) -> typing.Annotated[list[float], "FixedSize(8)"]:
        ...
    @property
    def leg_limits(self) -> LimbLimits:
        ...
    @property
    def trunk_references(self) -> TrunkReferences:
        """
        the references each stream starts from (unlearned unless a performer file gave them)
        """
class DepthIntrinsics:
    """
    A depth camera's pinhole model in OpenNI2's camera frame (x right, y up, z forward, metres): u = cx + fx x / z, v = cy - fy y / z.
    """
    @staticmethod
    def from_field_of_view(width_px: typing.SupportsInt | typing.SupportsIndex, height_px: typing.SupportsInt | typing.SupportsIndex, horizontal_fov_rad: typing.SupportsFloat | typing.SupportsIndex, vertical_fov_rad: typing.SupportsFloat | typing.SupportsIndex) -> DepthIntrinsics:
        """
        OpenNI2's own model of a depth stream of this size and these fields of view (radians).
        """
    def __init__(self, *, width_px: typing.SupportsInt | typing.SupportsIndex, height_px: typing.SupportsInt | typing.SupportsIndex, fx_px: typing.SupportsFloat | typing.SupportsIndex, fy_px: typing.SupportsFloat | typing.SupportsIndex, cx_px: typing.SupportsFloat | typing.SupportsIndex, cy_px: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Image size and focal lengths in pixels, the optical axis's column and row; ValueError naming a field out of its range.
        """
    def __repr__(self) -> str:
        ...
    def depth_to_world(self, u_px: typing.SupportsFloat | typing.SupportsIndex, v_px: typing.SupportsFloat | typing.SupportsIndex, z_m: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Pixel (u_px, v_px) at depth z_m to camera-frame metres (3,): OpenNI2's convertDepthToWorld.
        """
    def world_to_depth(self, p_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        A camera-frame point (3,) metres, z > 0, to (u_px, v_px, z_m): OpenNI2's convertWorldToDepth.
        """
    @property
    def cx_px(self) -> float:
        ...
    @property
    def cy_px(self) -> float:
        ...
    @property
    def fx_px(self) -> float:
        ...
    @property
    def fy_px(self) -> float:
        ...
    @property
    def height_px(self) -> int:
        ...
    @property
    def width_px(self) -> int:
        ...
class DepthImage:
    """
    The depth map that came with a pose frame, for the depth check of PoseFilter.update: depth_mm (height_px, width_px) uint16 millimetres along the optical axis, 0 = no depth, kept as given (no copy of a C-contiguous array).
    """
    def __init__(self, depth_mm: typing.Any, intrinsics: DepthIntrinsics) -> None:
        """
        ValueError naming depth_mm (not a uint16 array, or not of the intrinsics' shape) or a field of intrinsics.
        """
    @property
    def depth_mm(self) -> numpy.typing.NDArray[numpy.uint16]:
        ...
    @property
    def intrinsics(self) -> DepthIntrinsics:
        ...
class Placement:
    """
    How a chain is placed on the observation.
    
    Members:
    
      paper
    
      fit
    
      angles
    """
    __members__: typing.ClassVar[dict[str, Placement]]
    angles: typing.ClassVar[Placement]
    fit: typing.ClassVar[Placement]
    paper: typing.ClassVar[Placement]
    @typing.overload
    def __eq__(self, other: Placement) -> bool:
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
    def __ne__(self, other: Placement) -> bool:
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
class Interpolation:
    """
    Keyframe interpolation and its delay.
    
    Members:
    
      cubic
    
      linear
    
      none
    """
    __members__: typing.ClassVar[dict[str, Interpolation]]
    cubic: typing.ClassVar[Interpolation]
    linear: typing.ClassVar[Interpolation]
    none: typing.ClassVar[Interpolation]
    @typing.overload
    def __eq__(self, other: Interpolation) -> bool:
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
    def __ne__(self, other: Interpolation) -> bool:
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
class JointFlag:
    """
    Per-joint output flags (bit mask).
    
    Members:
    
      observed
    
      held
    
      corrected
    
      out_of_reach
    
      limited
    
      collision
    
      interpolated
    
      no_data
    
      distrusted
    
      swap_repaired
    
      depth_repaired
    """
    __members__: typing.ClassVar[dict[str, JointFlag]]
    collision: typing.ClassVar[JointFlag]
    corrected: typing.ClassVar[JointFlag]
    depth_repaired: typing.ClassVar[JointFlag]
    distrusted: typing.ClassVar[JointFlag]
    held: typing.ClassVar[JointFlag]
    interpolated: typing.ClassVar[JointFlag]
    limited: typing.ClassVar[JointFlag]
    no_data: typing.ClassVar[JointFlag]
    observed: typing.ClassVar[JointFlag]
    out_of_reach: typing.ClassVar[JointFlag]
    swap_repaired: typing.ClassVar[JointFlag]
    @typing.overload
    def __and__(self, other: JointFlag) -> int:
        ...
    @typing.overload
    def __and__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @typing.overload
    def __eq__(self, other: JointFlag) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    @typing.overload
    def __ge__(self, other: JointFlag) -> bool:
        ...
    @typing.overload
    def __ge__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    @typing.overload
    def __gt__(self, other: JointFlag) -> bool:
        ...
    @typing.overload
    def __gt__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    def __invert__(self) -> typing.Any:
        ...
    @typing.overload
    def __le__(self, other: JointFlag) -> bool:
        ...
    @typing.overload
    def __le__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __lt__(self, other: JointFlag) -> bool:
        ...
    @typing.overload
    def __lt__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: JointFlag) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    @typing.overload
    def __or__(self, other: JointFlag) -> int:
        ...
    @typing.overload
    def __or__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @typing.overload
    def __rand__(self, other: JointFlag) -> int:
        ...
    @typing.overload
    def __rand__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @typing.overload
    def __ror__(self, other: JointFlag) -> int:
        ...
    @typing.overload
    def __ror__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @typing.overload
    def __rxor__(self, other: JointFlag) -> int:
        ...
    @typing.overload
    def __rxor__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @typing.overload
    def __xor__(self, other: JointFlag) -> int:
        ...
    @typing.overload
    def __xor__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class StandInMode:
    """
    What replaces a joint that Eq. (1) rejects.
    
    Members:
    
      hold
    
      predict
    """
    __members__: typing.ClassVar[dict[str, StandInMode]]
    hold: typing.ClassVar[StandInMode]
    predict: typing.ClassVar[StandInMode]
    @typing.overload
    def __eq__(self, other: StandInMode) -> bool:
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
    def __ne__(self, other: StandInMode) -> bool:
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
class CollisionConfig:
    """
    Settings of the self-collision stage (Sec. 3).
    """
    fields: typing.ClassVar[tuple] = (('enabled', 'self-collision in the IK, the push-out of hands and elbows, and on interpolated poses (Algorithm 1, line 9)'), ('radius_scale', "factor on every default shape's radius and half width (SegmentShapeRatios), a factor in [0.25, 2]"), ('clearance_m', 'gap left by a hand or elbow pushed out of the head or trunk, metres in [0, 0.1]'), ('arm_torso', 'check forearms and hands against torso and pelvis, upper arms against the pelvis'), ('arm_head', 'check arm segments against the head'), ('arm_arm', 'check the two arms against each other'), ('arm_leg', 'check arm segments against leg segments'), ('leg_leg', 'check the two legs against each other'), ('leg_trunk', 'check the shanks against the trunk and head, the thighs against the head'))
    def __init__(self, enabled: bool = True, radius_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, clearance_m: typing.SupportsFloat | typing.SupportsIndex = 0.01, arm_torso: bool = True, arm_head: bool = True, arm_arm: bool = True, arm_leg: bool = True, leg_leg: bool = True, leg_trunk: bool = True) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def arm_arm(self) -> bool:
        """
        check the two arms against each other
        """
    @arm_arm.setter
    def arm_arm(self, arg0: bool) -> None:
        ...
    @property
    def arm_head(self) -> bool:
        """
        check arm segments against the head
        """
    @arm_head.setter
    def arm_head(self, arg0: bool) -> None:
        ...
    @property
    def arm_leg(self) -> bool:
        """
        check arm segments against leg segments
        """
    @arm_leg.setter
    def arm_leg(self, arg0: bool) -> None:
        ...
    @property
    def arm_torso(self) -> bool:
        """
        check forearms and hands against torso and pelvis, upper arms against the pelvis
        """
    @arm_torso.setter
    def arm_torso(self, arg0: bool) -> None:
        ...
    @property
    def clearance_m(self) -> float:
        """
        gap left by a hand or elbow pushed out of the head or trunk, metres in [0, 0.1]
        """
    @clearance_m.setter
    def clearance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def enabled(self) -> bool:
        """
        self-collision in the IK, the push-out of hands and elbows, and on interpolated poses (Algorithm 1, line 9)
        """
    @enabled.setter
    def enabled(self, arg0: bool) -> None:
        ...
    @property
    def leg_leg(self) -> bool:
        """
        check the two legs against each other
        """
    @leg_leg.setter
    def leg_leg(self, arg0: bool) -> None:
        ...
    @property
    def leg_trunk(self) -> bool:
        """
        check the shanks against the trunk and head, the thighs against the head
        """
    @leg_trunk.setter
    def leg_trunk(self, arg0: bool) -> None:
        ...
    @property
    def radius_scale(self) -> float:
        """
        factor on every default shape's radius and half width (SegmentShapeRatios), a factor in [0.25, 2]
        """
    @radius_scale.setter
    def radius_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class TrustConfig:
    """
    The model's own confidence in each observation.
    """
    fields: typing.ClassVar[tuple] = (('enabled', "the model's tests of each observation; off, only the tracker's confidence counts (Eq. (1) as published)"), ('length_scale_m', "an observed bone departing from the model's length by d weighs its distal joint (and the elbow or knee) by 1 / (1 + (d / length_scale_m)^2), metres in [0.005, 1]"), ('max_speed_m_s', "a joint observed moving faster than this relative to the torso root since the previous frame is weighted by (max_speed_m_s / speed)^2; a stand-in's velocity is capped to it, m/s in [0.5, 100]"), ('outside_limits_weight', "weight of a limb's middle and end joints when the observed chain breaks a joint limit (1: no test), a value in [0, 1]"), ('swap_margin_m', "a limb pair whose observed middle and end joints fit the previous pose's other side better by more than this sum of distances is swapped back, metres in (0, 10]"), ('flip_margin_share', "the whole body (shoulders, hips, limbs), or the legs with their hips, is relabelled left <-> right when its observed joints fit the previous pose better mirrored, by a sum of distances over this share of that pose's own left-right spread (each joint's distance to its namesake, summed; metres), and the trunk's right axis reversed with it (1: never, by the triangle inequality), a share of the spread in (0, 1]"), ('clavicle_length_scale_m', 'a shoulder whose distance from the neck departs from the learned one by d is weighted by w = 1 / (1 + (d / clavicle_length_scale_m)^2) and moved to w x the observation + (1 - w) x the learned place, metres in [0.005, 1]'), ('clavicle_learn_frames', "observed frames, each counted by its weight, averaged into each shoulder's learned place relative to the trunk before it is frozen, an integer in [1, 100000]"), ('neck_scale_m', "the neck is weighted by w = 1 - (1 - c(d_near)) c(d_width) c(d_pelvis), c(d) = 1 / (1 + (d / neck_scale_m)^2), from the departures of its distance to the nearer shoulder, of the shoulders' width and of their midpoint's distance from the pelvis; it and the head move by (1 - w) toward the neck's learned place between the shoulders, metres in [0.005, 1]"))
    def __init__(self, enabled: bool = True, length_scale_m: typing.SupportsFloat | typing.SupportsIndex = 0.08, max_speed_m_s: typing.SupportsFloat | typing.SupportsIndex = 8.0, outside_limits_weight: typing.SupportsFloat | typing.SupportsIndex = 0.5, swap_margin_m: typing.SupportsFloat | typing.SupportsIndex = 0.2, flip_margin_share: typing.SupportsFloat | typing.SupportsIndex = 0.5, clavicle_length_scale_m: typing.SupportsFloat | typing.SupportsIndex = 0.03, clavicle_learn_frames: typing.SupportsInt | typing.SupportsIndex = 60, neck_scale_m: typing.SupportsFloat | typing.SupportsIndex = 0.03) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def clavicle_learn_frames(self) -> int:
        """
        observed frames, each counted by its weight, averaged into each shoulder's learned place relative to the trunk before it is frozen, an integer in [1, 100000]
        """
    @clavicle_learn_frames.setter
    def clavicle_learn_frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def clavicle_length_scale_m(self) -> float:
        """
        a shoulder whose distance from the neck departs from the learned one by d is weighted by w = 1 / (1 + (d / clavicle_length_scale_m)^2) and moved to w x the observation + (1 - w) x the learned place, metres in [0.005, 1]
        """
    @clavicle_length_scale_m.setter
    def clavicle_length_scale_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def enabled(self) -> bool:
        """
        the model's tests of each observation; off, only the tracker's confidence counts (Eq. (1) as published)
        """
    @enabled.setter
    def enabled(self, arg0: bool) -> None:
        ...
    @property
    def flip_margin_share(self) -> float:
        """
        the whole body (shoulders, hips, limbs), or the legs with their hips, is relabelled left <-> right when its observed joints fit the previous pose better mirrored, by a sum of distances over this share of that pose's own left-right spread (each joint's distance to its namesake, summed; metres), and the trunk's right axis reversed with it (1: never, by the triangle inequality), a share of the spread in (0, 1]
        """
    @flip_margin_share.setter
    def flip_margin_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length_scale_m(self) -> float:
        """
        an observed bone departing from the model's length by d weighs its distal joint (and the elbow or knee) by 1 / (1 + (d / length_scale_m)^2), metres in [0.005, 1]
        """
    @length_scale_m.setter
    def length_scale_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_speed_m_s(self) -> float:
        """
        a joint observed moving faster than this relative to the torso root since the previous frame is weighted by (max_speed_m_s / speed)^2; a stand-in's velocity is capped to it, m/s in [0.5, 100]
        """
    @max_speed_m_s.setter
    def max_speed_m_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def neck_scale_m(self) -> float:
        """
        the neck is weighted by w = 1 - (1 - c(d_near)) c(d_width) c(d_pelvis), c(d) = 1 / (1 + (d / neck_scale_m)^2), from the departures of its distance to the nearer shoulder, of the shoulders' width and of their midpoint's distance from the pelvis; it and the head move by (1 - w) toward the neck's learned place between the shoulders, metres in [0.005, 1]
        """
    @neck_scale_m.setter
    def neck_scale_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outside_limits_weight(self) -> float:
        """
        weight of a limb's middle and end joints when the observed chain breaks a joint limit (1: no test), a value in [0, 1]
        """
    @outside_limits_weight.setter
    def outside_limits_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def swap_margin_m(self) -> float:
        """
        a limb pair whose observed middle and end joints fit the previous pose's other side better by more than this sum of distances is swapped back, metres in (0, 10]
        """
    @swap_margin_m.setter
    def swap_margin_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class StandInConfig:
    """
    What replaces a joint that Eq. (1) rejects.
    """
    fields: typing.ClassVar[tuple] = (('mode', '"hold" (Eq. (1) as published) or "predict" (the model\'s recent motion, decaying to rest, blended back to the observation)'), ('decay_s', "time constant of a predicted joint's velocity decay and of the blend back to the observation, seconds in [0.01, 5]"))
    def __init__(self, mode: StandInMode = StandInMode.hold, decay_s: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def decay_s(self) -> float:
        """
        time constant of a predicted joint's velocity decay and of the blend back to the observation, seconds in [0.01, 5]
        """
    @decay_s.setter
    def decay_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mode(self) -> StandInMode:
        """
        "hold" (Eq. (1) as published) or "predict" (the model's recent motion, decaying to rest, blended back to the observation)
        """
    @mode.setter
    def mode(self, arg0: StandInMode) -> None:
        ...
class SmootherConfig:
    """
    Fixed-lag smoothing inside the interpolation's delay.
    """
    fields: typing.ClassVar[tuple] = (('span_s', "past span of the local quadratic fit through the keyframes, whose look-ahead is the interpolation's delay (0: off, keyframes output as solved), seconds in [0, 2] (0: off)"))
    def __init__(self, span_s: typing.SupportsFloat | typing.SupportsIndex = 0.3) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def span_s(self) -> float:
        """
        past span of the local quadratic fit through the keyframes, whose look-ahead is the interpolation's delay (0: off, keyframes output as solved), seconds in [0, 2] (0: off)
        """
    @span_s.setter
    def span_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class FilterConfig:
    """
    Settings of the C++ pose filter.
    """
    fields: typing.ClassVar[tuple] = (('confidence_threshold', 'Eq. (1): joints below this confidence are replaced by previous values, a value in [0, 1]'), ('placement', '"paper" (chain root pinned, Algorithm 1), "fit" (correction shared along the chain) or "angles" (the tracker\'s bone directions at the model\'s lengths, from the root)'), ('interpolation', '"cubic" (2 frames of delay), "linear" (1) or "none" (0)'), ('output_rate_hz', 'output rate of filter_sequence and of the C++ update; 0 outputs one pose per input frame, at its timestamp, Hz in [0, 1000] (0: one pose per input frame)'), ('default_rate_hz', 'clock assumed when frames come without timestamps, Hz in (0, 1000]'), ('max_gap_s', 'with output_rate_hz, a longer gap between frames ends the stream (as flush) instead of being filled with interpolated poses, so the work per frame is bounded, seconds in (0, 3600]'), ('fit_iterations', 'projection sweeps of the "fit" placement, an integer in [1, 100]'), ('held_weight', 'weight in "fit" of a held joint (below the threshold), relative to a confidence of 1, a value in (0, 1]'), ('fit_max_root_shift_m', 'farthest the "fit" placement moves a shoulder or hip from the tracker\'s (the root is part of the trunk as well as of the limb), metres in [0, 0.2]'), ('collision', 'self-collision (Sec. 3, Fig. 3, Fig. 4c)'), ('trust', "the model's own confidence in each observation, multiplied with the tracker's before Eq. (1)"), ('stand_in', 'what replaces a joint that Eq. (1) rejects'), ('smoother', "fixed-lag smoothing inside the interpolation's delay"))
    def __init__(self, confidence_threshold: typing.SupportsFloat | typing.SupportsIndex = 0.5, placement: Placement = Placement.fit, interpolation: Interpolation = Interpolation.cubic, output_rate_hz: typing.SupportsFloat | typing.SupportsIndex = 0.0, default_rate_hz: typing.SupportsFloat | typing.SupportsIndex = 30.0, max_gap_s: typing.SupportsFloat | typing.SupportsIndex = 0.2, fit_iterations: typing.SupportsInt | typing.SupportsIndex = 10, held_weight: typing.SupportsFloat | typing.SupportsIndex = 0.25, fit_max_root_shift_m: typing.SupportsFloat | typing.SupportsIndex = 0.03, collision: CollisionConfig = ..., trust: TrustConfig = ..., stand_in: StandInConfig = ..., smoother: SmootherConfig = ...) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def collision(self) -> CollisionConfig:
        """
        self-collision (Sec. 3, Fig. 3, Fig. 4c)
        """
    @collision.setter
    def collision(self, arg0: CollisionConfig) -> None:
        ...
    @property
    def confidence_threshold(self) -> float:
        """
        Eq. (1): joints below this confidence are replaced by previous values, a value in [0, 1]
        """
    @confidence_threshold.setter
    def confidence_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def default_rate_hz(self) -> float:
        """
        clock assumed when frames come without timestamps, Hz in (0, 1000]
        """
    @default_rate_hz.setter
    def default_rate_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fit_iterations(self) -> int:
        """
        projection sweeps of the "fit" placement, an integer in [1, 100]
        """
    @fit_iterations.setter
    def fit_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def fit_max_root_shift_m(self) -> float:
        """
        farthest the "fit" placement moves a shoulder or hip from the tracker's (the root is part of the trunk as well as of the limb), metres in [0, 0.2]
        """
    @fit_max_root_shift_m.setter
    def fit_max_root_shift_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def held_weight(self) -> float:
        """
        weight in "fit" of a held joint (below the threshold), relative to a confidence of 1, a value in (0, 1]
        """
    @held_weight.setter
    def held_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def interpolation(self) -> Interpolation:
        """
        "cubic" (2 frames of delay), "linear" (1) or "none" (0)
        """
    @interpolation.setter
    def interpolation(self, arg0: Interpolation) -> None:
        ...
    @property
    def max_gap_s(self) -> float:
        """
        with output_rate_hz, a longer gap between frames ends the stream (as flush) instead of being filled with interpolated poses, so the work per frame is bounded, seconds in (0, 3600]
        """
    @max_gap_s.setter
    def max_gap_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def output_rate_hz(self) -> float:
        """
        output rate of filter_sequence and of the C++ update; 0 outputs one pose per input frame, at its timestamp, Hz in [0, 1000] (0: one pose per input frame)
        """
    @output_rate_hz.setter
    def output_rate_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def placement(self) -> Placement:
        """
        "paper" (chain root pinned, Algorithm 1), "fit" (correction shared along the chain) or "angles" (the tracker's bone directions at the model's lengths, from the root)
        """
    @placement.setter
    def placement(self, arg0: Placement) -> None:
        ...
    @property
    def smoother(self) -> SmootherConfig:
        """
        fixed-lag smoothing inside the interpolation's delay
        """
    @smoother.setter
    def smoother(self, arg0: SmootherConfig) -> None:
        ...
    @property
    def stand_in(self) -> StandInConfig:
        """
        what replaces a joint that Eq. (1) rejects
        """
    @stand_in.setter
    def stand_in(self, arg0: StandInConfig) -> None:
        ...
    @property
    def trust(self) -> TrustConfig:
        """
        the model's own confidence in each observation, multiplied with the tracker's before Eq. (1)
        """
    @trust.setter
    def trust(self, arg0: TrustConfig) -> None:
        ...
class Pose:
    """
    One output pose of the C++ core.
    """
    @property
    def flags(self) -> numpy.typing.NDArray[numpy.uint16]:
        """
        (J,) JointFlag bits.
        """
    @property
    def joint_angles_rad(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (A,) radians, named by joint_angle_names().
        """
    @property
    def positions_m(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (J, 3) metres.
        """
    @property
    def t_s(self) -> float:
        ...
class MirrorGroups:
    """
    A profile's left/right namesakes in the groups a tracker flips together (permutations: permutation[j] the joint whose observation j takes).
    """
    @property
    def body(self) -> list[int]:
        """
        every pair but the face's: the trunk with its limbs
        """
    @property
    def face(self) -> list[int]:
        """
        the head's pairs
        """
    @property
    def legs(self) -> list[int]:
        """
        the pairs from the hips down
        """
class HeightSource:
    """
    Where a height estimate comes from.
    
    Members:
    
      floor
    
      segments
    
      default_height
    """
    __members__: typing.ClassVar[dict[str, HeightSource]]
    default_height: typing.ClassVar[HeightSource]
    floor: typing.ClassVar[HeightSource]
    segments: typing.ClassVar[HeightSource]
    @typing.overload
    def __eq__(self, other: HeightSource) -> bool:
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
    def __ne__(self, other: HeightSource) -> bool:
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
class HeightSums:
    """
    Running sums of a stream's per-frame height estimates.
    """
    def __copy__(self) -> HeightSums:
        ...
    def __init__(self) -> None:
        ...
    def height_m(self, default_height_m: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        H so far: the floor's mean, else the segments', else default_height_m (m).
        """
    @property
    def floor_frames(self) -> int:
        ...
    @property
    def floor_total_m(self) -> float:
        ...
    @property
    def segments_frames(self) -> int:
        ...
    @property
    def segments_total_m(self) -> float:
        ...
    @property
    def source(self) -> HeightSource:
        ...
class PoseFilter:
    """
    Algorithm 1 for one tracked person.
    """
    def __init__(self, profile: SkeletonProfile, model: BodyModel, config: FilterConfig) -> None:
        ...
    def check_sequence(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, timestamps_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
        """
        Raises the ValueError filter_sequence would for these shapes or timestamps
        ("timestamps[k] = ..."), and does nothing else.
        """
    def filter_sequence(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, timestamps_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, bone_lengths_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> dict:
        """
        Filters a whole (T, J, 3) recording in C++ with the GIL released, from a fresh state.
        Returns a dict of arrays: positions (T', J, 3), joint_angles (T', A), flags (T', J),
        timestamps (T',).
        """
    def flush(self) -> list[Pose]:
        """
        Poses held back by the interpolation delay; ends the stream.
        """
    def reset(self) -> None:
        """
        Forgets the stream; the model and config stay.
        """
    def set_bone_lengths(self, bone_lengths_m: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(8)"]) -> None:
        """
        Replaces the bone lengths (metres, bone_names() order).
        """
    def set_segment_mesh(self, segment: str, vertices_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> None:
        """
        Gives a segment a triangle mesh as its detailed collision shape (see
        SelfCollision.set_segment_mesh); filter_sequence uses it too.
        """
    def update(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, t_s: typing.SupportsFloat | typing.SupportsIndex | None = None, depth: DepthImage | None = None, learner: typing.Any = None, learn_confidence_threshold: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> list[Pose]:
        """
        Filters one frame; returns the poses that became available (list of Pose). depth: the
        DepthImage that came with it (the depth check), or None. learner: called once the frame
        is accepted and before it is solved, as learner(observed (1, 8) m, positions,
        confidence), with the bones' observed_bone_lengths at learn_confidence_threshold; it
        returns the (8,) lengths in metres to solve the frame with, or None to keep the model's.
        What it raises, update raises, the filter unchanged.
        """
    @property
    def collision(self) -> SelfCollision:
        """
        A copy of the filter's self-collision model (SelfCollision).
        """
    @property
    def config(self) -> FilterConfig:
        ...
    @property
    def model(self) -> BodyModel:
        ...
    @property
    def profile(self) -> SkeletonProfile:
        ...
    @property
    def trunk_references(self) -> TrunkReferences:
        """
        the trunk's references as the stream has learned them so far
        """
class CaptureError(RuntimeError):
    pass
class DeviceInfo:
    """
    One OpenNI2 device.
    """
    def __repr__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def uri(self) -> str:
        ...
    @property
    def vendor(self) -> str:
        ...
class SensorType:
    """
    OpenNI2 sensor kinds.
    
    Members:
    
      ir
    
      color
    
      depth
    """
    __members__: typing.ClassVar[dict[str, SensorType]]
    color: typing.ClassVar[SensorType]
    depth: typing.ClassVar[SensorType]
    ir: typing.ClassVar[SensorType]
    @typing.overload
    def __eq__(self, other: SensorType) -> bool:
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
    def __ne__(self, other: SensorType) -> bool:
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
class VideoMode:
    """
    A stream's resolution, rate and pixel format.
    """
    def __repr__(self) -> str:
        ...
    @property
    def fps_hz(self) -> int:
        ...
    @property
    def height_px(self) -> int:
        ...
    @property
    def pixel_format(self) -> str:
        ...
    @property
    def width_px(self) -> int:
        ...
class StreamInfo:
    """
    One stream of a device or recording.
    """
    def __repr__(self) -> str:
        ...
    @property
    def frame_count(self) -> int:
        ...
    @property
    def horizontal_fov_rad(self) -> float:
        ...
    @property
    def mode(self) -> VideoMode:
        ...
    @property
    def sensor(self) -> str:
        ...
    @property
    def supported_modes(self) -> list[VideoMode]:
        ...
    @property
    def vertical_fov_rad(self) -> float:
        ...
class Skeleton:
    """
    One tracked person in one frame.
    """
    def __init__(self, user_id: typing.SupportsInt | typing.SupportsIndex, positions_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], confidence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def confidence(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def positions_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def user_id(self) -> int:
        ...
class Frame:
    """
    One captured depth frame, its colour frame and skeletons.
    """
    @property
    def color(self) -> typing.Any:
        """
        (H, W, 3) uint8 RGB, or None when the session has no colour stream.
        """
    @property
    def depth(self) -> numpy.typing.NDArray[numpy.uint16]:
        """
        (H, W) uint16 depth counts, depth_unit_m metres each, 0 = no depth (a view of the frame).
        """
    @property
    def depth_unit_m(self) -> float:
        ...
    @property
    def index(self) -> int:
        ...
    @property
    def skeletons(self) -> list[Skeleton]:
        ...
    @property
    def t_s(self) -> float:
        ...
class CaptureStats:
    """
    Counters of a session; a full queue drops its oldest frame.
    """
    def __repr__(self) -> str:
        ...
    @property
    def captured(self) -> int:
        ...
    @property
    def delivered(self) -> int:
        ...
    @property
    def dropped(self) -> int:
        ...
    @property
    def skipped(self) -> int:
        ...
class SkeletonSource:
    """
    Where a session's skeletons come from.
    """
    @property
    def profile(self) -> SkeletonProfile:
        ...
class KeraalFileSkeletonSource(SkeletonSource):
    """
    A recorded KERAAL Kinect v2 skeleton file, its rows paired with depth frames by index.
    """
    def __init__(self, path: str) -> None:
        ...
    @property
    def frame_count(self) -> int:
        ...
class NiteSkeletonSource(SkeletonSource):
    """
    NiTE2's user tracker on the session's own device, loaded from the user's installation.
    """
    def __init__(self, library_path: str = '') -> None:
        ...
class CaptureOptions:
    """
    Settings of a capture session.
    """
    def __init__(self, color: bool = True, queue_capacity: typing.SupportsInt | typing.SupportsIndex = 8, playback_speed: typing.SupportsFloat | typing.SupportsIndex = 1.0, frame_limit: typing.SupportsInt | typing.SupportsIndex = 0, depth_width_px: typing.SupportsInt | typing.SupportsIndex = 0, depth_height_px: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    @property
    def color(self) -> bool:
        ...
    @property
    def depth_height_px(self) -> int:
        ...
    @property
    def depth_width_px(self) -> int:
        ...
    @property
    def frame_limit(self) -> int:
        ...
    @property
    def playback_speed(self) -> float:
        ...
    @property
    def queue_capacity(self) -> int:
        ...
class Capture:
    """
    An opened device or recording with its capture thread.
    """
    def __init__(self, uri_or_path: str, options: CaptureOptions = ...) -> None:
        ...
    def depth_to_world_m(self, x_px: typing.SupportsFloat | typing.SupportsIndex, y_px: typing.SupportsFloat | typing.SupportsIndex, depth_m: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        OpenNI2's coordinate converter: a depth pixel at depth_m to camera-frame metres (3,).
        """
    def read(self, timeout_s: typing.SupportsFloat | typing.SupportsIndex) -> Frame | None:
        """
        The oldest queued frame, waiting up to timeout_s; None when the recording ended. Raises CaptureError on timeout or device failure.
        """
    def set_skeleton_source(self, source: SkeletonSource) -> None:
        ...
    def start(self) -> None:
        ...
    def start_recording(self, path: str) -> None:
        ...
    def stop(self) -> None:
        ...
    def stop_recording(self) -> None:
        ...
    def wait_captured(self, count: typing.SupportsInt | typing.SupportsIndex, timeout_s: typing.SupportsFloat | typing.SupportsIndex) -> bool:
        ...
    def world_to_depth(self, p_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        The inverse: camera-frame metres (3,) to (x_px, y_px, depth_m) on the depth map.
        """
    @property
    def depth_registered_to_color(self) -> bool:
        """
        True when the depth map is registered to the colour image (a live device
        that supports OpenNI2's registration, which the session switches on).
        """
    @property
    def is_recording_file(self) -> bool:
        ...
    @property
    def options(self) -> CaptureOptions:
        ...
    @property
    def running(self) -> bool:
        ...
    @property
    def stats(self) -> CaptureStats:
        ...
    @property
    def streams(self) -> list[StreamInfo]:
        ...
    @property
    def uri(self) -> str:
        ...
class RecordingInfo:
    """
    What an .oni recording holds.
    """
    @property
    def frame_count(self) -> int:
        ...
    @property
    def nominal_duration_s(self) -> float:
        ...
    @property
    def streams(self) -> list[StreamInfo]:
        ...
class PlacedShape:
    """
    One segment's collision shape placed in a pose: center (m) and rotation (columns
    x, y, z of its frame); capsules lie along z.
    """
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def half_size_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Box: half its size along x, y, z; mesh: of its bounding box, metres.
        """
    @property
    def kind(self) -> str:
        """
        'sphere', 'capsule', 'box' or 'mesh'.
        """
    @property
    def length_m(self) -> float:
        """
        Capsule axis length, metres.
        """
    @property
    def radius_m(self) -> float:
        """
        Sphere and capsule radius, metres.
        """
    @property
    def rotation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @property
    def segment(self) -> str:
        ...
class SelfCollision:
    """
    The two-level self-collision model of one performer (Sec. 3).
    """
    def __init__(self, profile: SkeletonProfile, model: BodyModel, config: CollisionConfig) -> None:
        ...
    def checks(self, a: str, b: str) -> bool:
        """
        True when the pair of segments is checked.
        """
    def clear_segment_mesh(self, segment: str) -> None:
        """
        Back to the segment's default shape.
        """
    def colliding_pairs(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> list[tuple[str, str]]:
        """
        The checked segment pairs that penetrate in one pose (J, 3), by name.
        """
    def max_penetration_m(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        Largest penetration depth (metres) over the checked segment pairs of one pose
        (J, 3); 0 when none penetrate. FCL contacts on the detailed shapes.
        """
    def radius_m(self, segment: str) -> float:
        """
        Radius (box: half depth) of a segment's default shape, metres.
        """
    def set_bone_lengths(self, bone_lengths_m: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(8)"]) -> None:
        """
        Resizes the default shapes for new bone lengths (metres, bone_names() order).
        """
    def set_segment_mesh(self, segment: str, vertices_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> None:
        """
        Gives a segment a triangle mesh: vertices_m (V, 3) metres in the segment's frame,
        triangles (F, 3) vertex indices. KeyError for an unknown segment name.
        """
    def shapes(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> list[PlacedShape]:
        """
        Every segment's shape (PlacedShape) as the checks place it in one pose (J, 3), in
        segment_names() order.
        """
    @property
    def height_m(self) -> float:
        """
        Standing height the default shapes are sized from, metres.
        """
class MultiFilterConfig:
    """
    How bodies come, go and are taken over by a new id in a MultiFilter.
    """
    fields: typing.ClassVar[tuple] = (('retire_after_s', 'a body unseen this long is retired; its id starts afresh if it returns, seconds in (0, 3600]'), ('restart_distance_m', 'a body back after a frame or more unseen whose torso root moved farther than this starts over, metres in (0, 100]'), ('takeover_window_s', 'a new id may take over a body lost at most this long ago (and not yet retired), seconds in [0, 3600] (0: never)'), ('takeover_distance_m', "a new id's torso root must lie this close to where the lost body was heading, metres in (0, 100]"), ('takeover_bone_tolerance_m', "the RMS of the new id's observed bone lengths minus the lost body's learned ones must be at most this, metres in (0, 1]"))
    def __init__(self, retire_after_s: typing.SupportsFloat | typing.SupportsIndex = 5.0, restart_distance_m: typing.SupportsFloat | typing.SupportsIndex = 0.5, takeover_window_s: typing.SupportsFloat | typing.SupportsIndex = 1.0, takeover_distance_m: typing.SupportsFloat | typing.SupportsIndex = 0.5, takeover_bone_tolerance_m: typing.SupportsFloat | typing.SupportsIndex = 0.045) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def restart_distance_m(self) -> float:
        """
        a body back after a frame or more unseen whose torso root moved farther than this starts over, metres in (0, 100]
        """
    @restart_distance_m.setter
    def restart_distance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def retire_after_s(self) -> float:
        """
        a body unseen this long is retired; its id starts afresh if it returns, seconds in (0, 3600]
        """
    @retire_after_s.setter
    def retire_after_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def takeover_bone_tolerance_m(self) -> float:
        """
        the RMS of the new id's observed bone lengths minus the lost body's learned ones must be at most this, metres in (0, 1]
        """
    @takeover_bone_tolerance_m.setter
    def takeover_bone_tolerance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def takeover_distance_m(self) -> float:
        """
        a new id's torso root must lie this close to where the lost body was heading, metres in (0, 100]
        """
    @takeover_distance_m.setter
    def takeover_distance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def takeover_window_s(self) -> float:
        """
        a new id may take over a body lost at most this long ago (and not yet retired), seconds in [0, 3600] (0: never)
        """
    @takeover_window_s.setter
    def takeover_window_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BodyRoster:
    """
    Which bodies each frame starts, keeps and retires (MultiFilter's rules).
    """
    def __init__(self, profile: SkeletonProfile, config: MultiFilterConfig, confidence_threshold: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __len__(self) -> int:
        ...
    def observe(self, bodies: collections.abc.Sequence, t_s: typing.SupportsFloat | typing.SupportsIndex) -> tuple[list[int], list[int], list[int]]:
        """
        One tracker frame: bodies a sequence of (body_id, positions (J, 3), confidence (J,)
        or None), t_s seconds. Checks the whole frame first (ValueError naming the argument,
        nothing changed). Returns (retired, started, performers): drop the retired
        performers' filters, then make a fresh one for each started one, then feed each body
        to the filter of performers[b], the first id of the person it is (its own, or that of
        the lost body it took over).
        """
    def set_bone_lengths(self, performer: typing.SupportsInt | typing.SupportsIndex, bone_lengths_m: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(8)"]) -> None:
        """
        The (8,) lengths (m, bone_names() order) a live performer's filter has learned, which
        a new id's observed ones must match to take it over. IndexError for an id
        that is not live, ValueError for a length not finite and > 0.
        """
    def spans(self, frames: collections.abc.Sequence, timestamps_s: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], learn: collections.abc.Callable[[int, bool, int, int], typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(8)"]] = None) -> list:
        """
        A whole recording, frames[k] the bodies of the frame at timestamps_s[k] (as observe
        takes them), split as a fresh roster of these settings would: a list of (performer,
        frame indices, slots), one for each run of a performer under one filter, in the order
        they start. learn(performer, started, k, slot) -> (8,) lengths: the performer's
        learned lengths after that body's frame k, as its filter would have learned them
        (None: nothing is taken over). This roster is not changed. ValueError naming the bad
        argument.
        """
    def tracker_id(self, performer: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        The tracker id a live performer has now.
        """
    @property
    def config(self) -> MultiFilterConfig:
        ...
    @property
    def ids(self) -> list[int]:
        """
        The live ids, ascending.
        """
class MultiFilter:
    """
    Algorithm 1 for every tracked person: one PoseFilter per body id.
    """
    def __init__(self, profile: SkeletonProfile, model: BodyModel, config: FilterConfig, multi_config: MultiFilterConfig = ...) -> None:
        ...
    def __len__(self) -> int:
        """
        Number of live filters.
        """
    def filter_sequence(self, frames: collections.abc.Sequence, timestamps_s: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> dict:
        """
        Filters a whole recording, frames[k] the bodies of the frame at timestamps_s[k], from a
        fresh state (GIL released; this filter's stream is kept apart): {body_id: dict of
        arrays as PoseFilter.filter_sequence's}, what update over it and flush release.
        """
    def flush(self) -> dict[int, list[Pose]]:
        """
        {body_id: [Pose, ...]} held back by each live filter's delay; every body is forgotten.
        """
    def update(self, bodies: collections.abc.Sequence, t_s: typing.SupportsFloat | typing.SupportsIndex, depth: DepthImage | None = None) -> dict[int, list[Pose]]:
        """
        Filters one tracker frame: bodies a sequence of (body_id, positions (J, 3),
        confidence (J,) or None), t_s seconds, depth the DepthImage that came with it or None.
        Returns {body_id: [Pose, ...]} of the poses
        released, oldest first; a body retired or restarted by this frame gives the poses
        its old filter held back first.
        """
    @property
    def ids(self) -> list[int]:
        """
        The live ids, ascending.
        """
class OneEuroConfig:
    """
    One Euro filter settings (Casiez et al. 2012); the paper's defaults.
    """
    fields: typing.ClassVar[tuple] = (('min_cutoff_hz', 'cutoff at rest, hertz in (0, 1000]'), ('beta', 'cutoff added per unit of filtered speed, Hz per m/s, a value in [0, 1000]'), ('d_cutoff_hz', "cutoff of the speed's own low-pass, hertz in (0, 1000]"))
    def __init__(self, min_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 1.0, beta: typing.SupportsFloat | typing.SupportsIndex = 0.0, d_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def beta(self) -> float:
        """
        cutoff added per unit of filtered speed, Hz per m/s, a value in [0, 1000]
        """
    @beta.setter
    def beta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def d_cutoff_hz(self) -> float:
        """
        cutoff of the speed's own low-pass, hertz in (0, 1000]
        """
    @d_cutoff_hz.setter
    def d_cutoff_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_cutoff_hz(self) -> float:
        """
        cutoff at rest, hertz in (0, 1000]
        """
    @min_cutoff_hz.setter
    def min_cutoff_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class HoltConfig:
    """
    The Kinect SDK's joint filter settings (TransformSmoothParameters); its defaults.
    """
    fields: typing.ClassVar[tuple] = (('smoothing', 'weight of the prediction against the sample, a value in [0, 1]'), ('correction', 'how fast the trend follows the filtered motion, a value in [0, 1]'), ('prediction', 'frames the output is predicted ahead along the trend, frames in [0, 10]'), ('jitter_radius_m', 'below this move a sample is pulled toward the previous output, metres in (0, 1]'), ('max_deviation_radius_m', 'farthest the output may stray from the sample, metres in (0, 1]'))
    def __init__(self, smoothing: typing.SupportsFloat | typing.SupportsIndex = 0.5, correction: typing.SupportsFloat | typing.SupportsIndex = 0.5, prediction: typing.SupportsFloat | typing.SupportsIndex = 0.5, jitter_radius_m: typing.SupportsFloat | typing.SupportsIndex = 0.05, max_deviation_radius_m: typing.SupportsFloat | typing.SupportsIndex = 0.04) -> None:
        """
        Keyword construction; every field defaults to the C++ default. ValueError
        naming the field for a value out of its range.
        """
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        """
        ValueError naming the field, its value and the allowed range (after setting fields).
        """
    @property
    def correction(self) -> float:
        """
        how fast the trend follows the filtered motion, a value in [0, 1]
        """
    @correction.setter
    def correction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def jitter_radius_m(self) -> float:
        """
        below this move a sample is pulled toward the previous output, metres in (0, 1]
        """
    @jitter_radius_m.setter
    def jitter_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_deviation_radius_m(self) -> float:
        """
        farthest the output may stray from the sample, metres in (0, 1]
        """
    @max_deviation_radius_m.setter
    def max_deviation_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prediction(self) -> float:
        """
        frames the output is predicted ahead along the trend, frames in [0, 10]
        """
    @prediction.setter
    def prediction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def smoothing(self) -> float:
        """
        weight of the prediction against the sample, a value in [0, 1]
        """
    @smoothing.setter
    def smoothing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class OneEuroFilter:
    """
    The One Euro filter per coordinate of J joints.
    """
    def __init__(self, config: OneEuroConfig, joint_count: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def filter_sequence(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], timestamps_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Filters a (T, J, 3) recording at (T,) increasing times from a fresh state, GIL released.
        """
    def reset(self) -> None:
        """
        Forgets the stream.
        """
    def update(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], t_s: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Filters one (J, 3) frame at t_s seconds, after the previous frame's; NaN where missing.
        """
    @property
    def config(self) -> OneEuroConfig:
        ...
    @property
    def joint_count(self) -> int:
        ...
class HoltFilter:
    """
    The Kinect SDK's Holt double-exponential filter per joint.
    """
    def __init__(self, config: HoltConfig, joint_count: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def filter_sequence(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Filters a (T, J, 3) recording from a fresh state, GIL released.
        """
    def reset(self) -> None:
        """
        Forgets the stream.
        """
    def update(self, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Filters one (J, 3) frame; NaN where missing.
        """
    @property
    def config(self) -> HoltConfig:
        ...
    @property
    def joint_count(self) -> int:
        ...
class Performer:
    """
    A learned performer as C++ load_performer reads it.
    """
    @property
    def config(self) -> FilterConfig:
        """
        the core's config
        """
    @property
    def height_m(self) -> float:
        """
        height estimate, metres
        """
    @property
    def height_source(self) -> str:
        """
        where the height estimate came from
        """
    @property
    def model(self) -> BodyModel:
        """
        the learned bone lengths with the default limits
        """
    @property
    def profile(self) -> str:
        """
        tracker profile name
        """
def add_height_estimates(sums: HeightSums, profile: SkeletonProfile, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence_threshold: typing.SupportsFloat | typing.SupportsIndex, bone_lengths: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], floor_plane: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, default_height_m: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Adds the height estimates (Sec. 4) of frames positions (T, J, 3) m, confidence (T, J), with
    their observed_bone_lengths (T, 8), to sums in frame order; returns H after each (T,) m.
    From the floor (floor_plane (a, b, c, d) if given, else estimated under a standing
    performer): the head's height over it / Contini's eye height; from the segments: the
    mean of each observed bone's length / Contini's ratio.
    """
def bone_names() -> typing.Annotated[list[str], "FixedSize(8)"]:
    """
    Modelled bone names, in the core's bone order.
    """
def built_with_openni2() -> bool:
    """
    True when kinfilter was built with the OpenNI2 headers (capture available).
    """
def contini_ratios() -> dict:
    """
    Segment lengths as fractions of standing height (Drillis & Contini 1966).
    """
def depth_intrinsics(stream: StreamInfo) -> DepthIntrinsics:
    """
    The depth check's camera model (DepthIntrinsics) of a depth stream: OpenNI2's own, from its
    mode and fields of view. Raises CaptureError for another stream or one with no field of view.
    """
@typing.overload
def frame_times_ns(filter: PoseFilter, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], timestamps_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, bone_lengths_m: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> list[float]:
    """
    Wall time (ns) of each frame of a (T, J, 3) recording through a fresh copy of the filter,
    timed in C++: a PoseFilter with (T, J) confidence and (T, 8) bone lengths as filter_sequence
    takes them (its flush counted in the last frame); a OneEuroFilter; a HoltFilter (timestamps
    unused).
    """
@typing.overload
def frame_times_ns(filter: OneEuroFilter, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], timestamps_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> list[float]:
    ...
@typing.overload
def frame_times_ns(filter: HoltFilter, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], timestamps_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> list[float]:
    ...
def interpolation_delay_frames(mode: Interpolation) -> int:
    """
    Frames of delay of an interpolation mode (cubic 2, linear 1, none 0).
    """
def joint_angle_names() -> typing.Annotated[list[str], "FixedSize(16)"]:
    """
    Names of a pose's joint angles, in order.
    """
def limb_names() -> typing.Annotated[list[str], "FixedSize(4)"]:
    """
    Limb names, in the core's limb order.
    """
def list_devices() -> list[DeviceInfo]:
    """
    Devices OpenNI2 sees now (list of DeviceInfo).
    """
def load_openni2(library_path: str = '') -> None:
    """
    Loads and initialises OpenNI2 from library_path ('' = libOpenNI2.so.0); once per process.
    """
def load_performer(path: str) -> Performer:
    """
    Reads a performer file; ValueError naming the file and the key (and its line).
    """
def mirror_groups(profile: SkeletonProfile) -> MirrorGroups:
    """
    The profile's mirror image by label, as the swap repair exchanges it.
    """
def observed_bone_lengths(profile: SkeletonProfile, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], confidence_threshold: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    (T, 8) what each modelled bone (bone_names()) measures in each frame of positions (T, J, 3)
    m with confidence (T, J): the distance between its end joints, NaN where either is missing
    (non-finite, or beyond max_coordinate_m) or less confident than confidence_threshold, or
    where the distance is outside [BodyModel.min_bone_length_m, max_bone_length_m]. The
    samples of Eq. (3) that the limb learner averages.
    """
def openni2_library_path() -> str:
    """
    Path of the loaded libOpenNI2 (loads the system's when none is loaded).
    """
def profile(name: str) -> SkeletonProfile:
    """
    The shipped profile of this name; ValueError listing the known names if unknown.
    """
def profile_names() -> list[str]:
    """
    Names of the shipped skeleton profiles.
    """
def read_keraal_kinect_table(path: str) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 175]"]:
    """
    Every number of a KERAAL Kinect v2 file, (T, 175): joint j's x, y, z (m) and qx, qy,
    qz, qw at columns 7 j to 7 j + 6; blank lines skipped, nan a missing joint. ValueError
    "'PATH': line N: ..." for a bad field or count, RuntimeError if it cannot be opened.
    """
def record(uri: str, path: str, frame_count: typing.SupportsInt | typing.SupportsIndex, timeout_s: typing.SupportsFloat | typing.SupportsIndex, options: CaptureOptions = ...) -> int:
    """
    Records frame_count depth frames from uri to an .oni file; returns the frames it holds.
    """
def recording_info(path: str) -> RecordingInfo:
    """
    Streams, modes, frame count and nominal duration of an .oni recording.
    """
def segment_names() -> typing.Annotated[list[str], "FixedSize(13)"]:
    """
    Names of the body segments with a collision shape.
    """
PERFORMER_FILE_VERSION: int = 2
height_range_m: tuple = (0.5, 2.8)
max_coordinate_m: float = 1000.0
