"""Skeleton structure the trackers' profiles do not carry: each profile's joint hierarchy (for
the BVH writer), and named mappings of motion-capture skeletons onto a profile (for the BVH and
C3D readers), so motion capture filters like tracker output."""

from __future__ import annotations

from typing import Dict, Tuple

import numpy as np

from kinfilter import _core
from kinfilter.formats.recording import Recording

# (joint, parent) in each profile, the root first; a parent's first-listed child is the one its
# BVH rotation points at. Kinect v2 and k4abt as their SDKs draw the bones, NiTE from its torso.
HIERARCHIES: Dict[str, Tuple[Tuple[str, str], ...]] = {
    "kinect_v2": (
        ("SpineBase", ""), ("SpineMid", "SpineBase"), ("SpineShoulder", "SpineMid"), ("Neck", "SpineShoulder"),
        ("Head", "Neck"),
        ("ShoulderLeft", "SpineShoulder"), ("ElbowLeft", "ShoulderLeft"), ("WristLeft", "ElbowLeft"),
        ("HandLeft", "WristLeft"), ("HandTipLeft", "HandLeft"), ("ThumbLeft", "WristLeft"),
        ("ShoulderRight", "SpineShoulder"), ("ElbowRight", "ShoulderRight"), ("WristRight", "ElbowRight"),
        ("HandRight", "WristRight"), ("HandTipRight", "HandRight"), ("ThumbRight", "WristRight"),
        ("HipLeft", "SpineBase"), ("KneeLeft", "HipLeft"), ("AnkleLeft", "KneeLeft"), ("FootLeft", "AnkleLeft"),
        ("HipRight", "SpineBase"), ("KneeRight", "HipRight"), ("AnkleRight", "KneeRight"),
        ("FootRight", "AnkleRight"),
    ),
    "azure_kinect": (
        ("PELVIS", ""), ("SPINE_NAVEL", "PELVIS"), ("SPINE_CHEST", "SPINE_NAVEL"), ("NECK", "SPINE_CHEST"),
        ("HEAD", "NECK"), ("NOSE", "HEAD"), ("EYE_LEFT", "HEAD"), ("EAR_LEFT", "HEAD"), ("EYE_RIGHT", "HEAD"),
        ("EAR_RIGHT", "HEAD"),
        ("CLAVICLE_LEFT", "SPINE_CHEST"), ("SHOULDER_LEFT", "CLAVICLE_LEFT"), ("ELBOW_LEFT", "SHOULDER_LEFT"),
        ("WRIST_LEFT", "ELBOW_LEFT"), ("HAND_LEFT", "WRIST_LEFT"), ("HANDTIP_LEFT", "HAND_LEFT"),
        ("THUMB_LEFT", "WRIST_LEFT"),
        ("CLAVICLE_RIGHT", "SPINE_CHEST"), ("SHOULDER_RIGHT", "CLAVICLE_RIGHT"),
        ("ELBOW_RIGHT", "SHOULDER_RIGHT"), ("WRIST_RIGHT", "ELBOW_RIGHT"), ("HAND_RIGHT", "WRIST_RIGHT"),
        ("HANDTIP_RIGHT", "HAND_RIGHT"), ("THUMB_RIGHT", "WRIST_RIGHT"),
        ("HIP_LEFT", "PELVIS"), ("KNEE_LEFT", "HIP_LEFT"), ("ANKLE_LEFT", "KNEE_LEFT"), ("FOOT_LEFT", "ANKLE_LEFT"),
        ("HIP_RIGHT", "PELVIS"), ("KNEE_RIGHT", "HIP_RIGHT"), ("ANKLE_RIGHT", "KNEE_RIGHT"),
        ("FOOT_RIGHT", "ANKLE_RIGHT"),
    ),
    # MediaPipe's landmarks from the two joints kinfilter adds (mediapipe_source): the pelvis and
    # the neck, the midpoints of the hips and of the shoulders.
    "blazepose": (
        ("pelvis", ""), ("neck", "pelvis"), ("nose", "neck"),
        ("left_eye_inner", "nose"), ("left_eye", "left_eye_inner"), ("left_eye_outer", "left_eye"),
        ("left_ear", "left_eye_outer"), ("right_eye_inner", "nose"), ("right_eye", "right_eye_inner"),
        ("right_eye_outer", "right_eye"), ("right_ear", "right_eye_outer"), ("mouth_left", "nose"),
        ("mouth_right", "nose"),
        ("left_shoulder", "neck"), ("left_elbow", "left_shoulder"), ("left_wrist", "left_elbow"),
        ("left_index", "left_wrist"), ("left_pinky", "left_wrist"), ("left_thumb", "left_wrist"),
        ("right_shoulder", "neck"), ("right_elbow", "right_shoulder"), ("right_wrist", "right_elbow"),
        ("right_index", "right_wrist"), ("right_pinky", "right_wrist"), ("right_thumb", "right_wrist"),
        ("left_hip", "pelvis"), ("left_knee", "left_hip"), ("left_ankle", "left_knee"),
        ("left_foot_index", "left_ankle"), ("left_heel", "left_ankle"),
        ("right_hip", "pelvis"), ("right_knee", "right_hip"), ("right_ankle", "right_knee"),
        ("right_foot_index", "right_ankle"), ("right_heel", "right_ankle"),
    ),
    "openni": (
        ("Torso", ""), ("Neck", "Torso"), ("Head", "Neck"),
        ("LeftShoulder", "Neck"), ("LeftElbow", "LeftShoulder"), ("LeftHand", "LeftElbow"),
        ("RightShoulder", "Neck"), ("RightElbow", "RightShoulder"), ("RightHand", "RightElbow"),
        ("LeftHip", "Torso"), ("LeftKnee", "LeftHip"), ("LeftFoot", "LeftKnee"),
        ("RightHip", "Torso"), ("RightKnee", "RightHip"), ("RightFoot", "RightKnee"),
    ),
}

# Named mappings: the profile they fill, and for each of its joints the source joint feeding it.
# "cmu": the CMU motion-capture database's skeleton as its BVH conversions name it (kinfilter.datasets'
# cmu_mocap file); it has no hand tip, so a Kinect hand and hand tip share the fingers.
MAPPINGS: Dict[str, Tuple[str, Dict[str, str]]] = {
    "cmu": ("kinect_v2", {
        "SpineBase": "Hips", "SpineMid": "Chest", "Neck": "Neck", "Head": "Head",
        "ShoulderLeft": "LeftShoulder", "ElbowLeft": "LeftElbow", "WristLeft": "LeftWrist",
        "HandLeft": "LFingers", "ShoulderRight": "RightShoulder", "ElbowRight": "RightElbow",
        "WristRight": "RightWrist", "HandRight": "RFingers", "HipLeft": "LeftHip", "KneeLeft": "LeftKnee",
        "AnkleLeft": "LeftAnkle", "FootLeft": "LeftToe", "HipRight": "RightHip", "KneeRight": "RightKnee",
        "AnkleRight": "RightAnkle", "FootRight": "RightToe", "SpineShoulder": "lowerneck",
        "HandTipLeft": "LFingers", "ThumbLeft": "LThumb", "HandTipRight": "RFingers", "ThumbRight": "RThumb",
    }),
}


def map_onto_profile(recording: Recording) -> Recording:
    """The recording in a profile's layout: reordered when its joints are a profile's (as a
    BVH of kinfilter's output lists them in hierarchy order), else through the first named
    mapping whose source joints it all has (a note says which); unchanged when none fits."""
    for profile_name in _core.profile_names():
        names = tuple(_core.profile(profile_name).joint_names)
        if sorted(names) == sorted(recording.joint_names):
            return _select(recording, profile_name, [recording.joint_names.index(j) for j in names], "")
    for mapping_name, (profile_name, source_of) in MAPPINGS.items():
        if not set(source_of.values()) <= set(recording.joint_names):
            continue
        names = tuple(_core.profile(profile_name).joint_names)
        index = [recording.joint_names.index(source_of[joint]) for joint in names]
        return _select(recording, profile_name, index,
                       f"joints mapped from the {mapping_name!r} skeleton onto the {profile_name!r} profile")
    return recording


def _select(recording: Recording, profile_name: str, index, note: str) -> Recording:
    return Recording(
        positions_m=np.ascontiguousarray(recording.positions_m[:, index]),
        confidence=np.ascontiguousarray(recording.confidence[:, index]),
        timestamps_s=recording.timestamps_s,
        profile=profile_name,
        joint_names=tuple(_core.profile(profile_name).joint_names),
        orientations=None if recording.orientations is None else recording.orientations[:, index],
        note="; ".join(n for n in (recording.note, note) if n),
    )
