%!  kitchen.pl -- HAND-MADE fact fixture for the plunit tests in queries/params/*.plt
%
%   Written by hand in the kb_facts layout of queries/mirror.py (canonical
%   IRIs), like mini.pl: one robot kitchen and one VR demonstration, small
%   enough to work the motion parameters out on paper. It loads
%   mini_poses.pl (the pose-lookup stubs) and adds its pose samples there.
%
%   K = knowrob.owl#, L = unreal_log.owl#, M = u_map.owl#; poses
%   [X,Y,Z,QX,QY,QZ,QW] (metres, quaternion x-y-z-w), boxes [D,W,H].
%
%   Robot kitchen, map M:SemanticMap_rk (environment tag rk):
%     M:Floor_rk    Floor        [2.0, 1.25, -0.05]  [4.0, 2.5, 0.1]   room x 0..4, y 0..2.5
%     M:Counter_rk  CounterTop   [0.5, 1.0, 0.45]    [0.6, 1.2, 0.9]   x 0.2..0.8, y 0.4..1.6, top 0.9
%     M:Table_rk    DiningTable  [3.0, 1.0, 0.375]   [0.8, 1.2, 0.75]  x 2.6..3.4, y 0.4..1.6, top 0.75
%   all unrotated.
%
%   VR episode L:UnrealExperiment_b_1 (tag b_1, batch b), map M:SemanticMap_v:
%     L:Floor_v     Floor        [2.0, 0.0, -0.05]   [6.0, 4.0, 0.1]
%     L:Counter_v   CounterTop   [1.0, 0.0, 0.45]    [0.4, 0.8, 0.9]   top 0.9
%     L:Table_v     DiningTable  [3.0, 0.0, 0.36]    [1.0, 1.0, 0.72]  top 0.72
%   L:GraspingSomething_v1  2.0 .. 4.0   objectActedOn Bowl_v, performedBy RightHand_v
%   L:TouchingSituation_v1  0.0 .. 1.95  inContact Bowl_v, Counter_v (ends 0.05 s before the grasp)
%   L:TouchingSituation_v2  4.5 .. 10.0  inContact Bowl_v, Table_v
%   L:Cup_v is a cup that is never grasped; L:Head_v the CharacterCamera.
%   Tracked (track name = local name): Bowl_v, Head_v, RightHand_v:
%     Bowl_v       0.0 [1.1, 0.2, 0.935]  on the counter, 0.1 m along x and 0.2 m along y from its centre
%                  4.5 [2.7, 0.05, 0.755] on the table, 0.2 m in from its -x edge
%     Head_v       0.0 [1.9, 0.2, 1.6] looking along -x (yaw pi, q = [0,0,1,0]), 0.7 m off the counter's edge
%                  3.5 [2.2, 0.1, 1.5] looking along +x, at the table's -x side
%     RightHand_v  0.0 [1.1, 0.2, 1.1] above the bowl
%
%   TBox closure (reflexive, transitive): DiningTable < Table <
%   HorizontalSupportingSurface < PhysicalObject; CounterTop <
%   HorizontalSupportingSurface; Floor, Container, CharacterCamera, Hand <
%   PhysicalObject; Bowl, Cup < Container; LeftHand, RightHand < Hand;
%   GraspingSomething, TouchingSituation, UnrealExperiment < Event.

:- use_module(mini_poses).

%   ---- TBox ---------------------------------------------------------------

kb_facts:sub('http://knowrob.org/kb/knowrob.owl#PhysicalObject', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#HorizontalSupportingSurface', 'http://knowrob.org/kb/knowrob.owl#HorizontalSupportingSurface').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#HorizontalSupportingSurface', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Table', 'http://knowrob.org/kb/knowrob.owl#HorizontalSupportingSurface').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Table', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Table', 'http://knowrob.org/kb/knowrob.owl#Table').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#DiningTable', 'http://knowrob.org/kb/knowrob.owl#DiningTable').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#DiningTable', 'http://knowrob.org/kb/knowrob.owl#HorizontalSupportingSurface').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#DiningTable', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#DiningTable', 'http://knowrob.org/kb/knowrob.owl#Table').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#CounterTop', 'http://knowrob.org/kb/knowrob.owl#CounterTop').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#CounterTop', 'http://knowrob.org/kb/knowrob.owl#HorizontalSupportingSurface').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#CounterTop', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Floor', 'http://knowrob.org/kb/knowrob.owl#Floor').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Floor', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Container', 'http://knowrob.org/kb/knowrob.owl#Container').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Container', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Bowl', 'http://knowrob.org/kb/knowrob.owl#Bowl').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Bowl', 'http://knowrob.org/kb/knowrob.owl#Container').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Bowl', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Cup', 'http://knowrob.org/kb/knowrob.owl#Container').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Cup', 'http://knowrob.org/kb/knowrob.owl#Cup').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Cup', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#CharacterCamera', 'http://knowrob.org/kb/knowrob.owl#CharacterCamera').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#CharacterCamera', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Hand', 'http://knowrob.org/kb/knowrob.owl#Hand').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Hand', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#LeftHand', 'http://knowrob.org/kb/knowrob.owl#Hand').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#LeftHand', 'http://knowrob.org/kb/knowrob.owl#LeftHand').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#LeftHand', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#RightHand', 'http://knowrob.org/kb/knowrob.owl#Hand').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#RightHand', 'http://knowrob.org/kb/knowrob.owl#PhysicalObject').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#RightHand', 'http://knowrob.org/kb/knowrob.owl#RightHand').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#Event', 'http://knowrob.org/kb/knowrob.owl#Event').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#GraspingSomething', 'http://knowrob.org/kb/knowrob.owl#Event').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#GraspingSomething', 'http://knowrob.org/kb/knowrob.owl#GraspingSomething').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#TouchingSituation', 'http://knowrob.org/kb/knowrob.owl#Event').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#TouchingSituation', 'http://knowrob.org/kb/knowrob.owl#TouchingSituation').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#UnrealExperiment', 'http://knowrob.org/kb/knowrob.owl#Event').
kb_facts:sub('http://knowrob.org/kb/knowrob.owl#UnrealExperiment', 'http://knowrob.org/kb/knowrob.owl#UnrealExperiment').

kb_facts:subprop('http://knowrob.org/kb/knowrob.owl#objectActedOn', 'http://knowrob.org/kb/knowrob.owl#objectActedOn').
kb_facts:subprop('http://knowrob.org/kb/knowrob.owl#inContact', 'http://knowrob.org/kb/knowrob.owl#inContact').
kb_facts:subprop('http://knowrob.org/kb/knowrob.owl#performedBy', 'http://knowrob.org/kb/knowrob.owl#performedBy').

kb_facts:name(bowl, 'http://knowrob.org/kb/knowrob.owl#Bowl').
kb_facts:name(cup, 'http://knowrob.org/kb/knowrob.owl#Cup').
kb_facts:name(diningtable, 'http://knowrob.org/kb/knowrob.owl#DiningTable').
kb_facts:name(countertop, 'http://knowrob.org/kb/knowrob.owl#CounterTop').
kb_facts:name(rk, 'http://knowrob.org/kb/u_map.owl#SemanticMap_rk').

%   ---- Maps ---------------------------------------------------------------

kb_facts:environment('http://knowrob.org/kb/u_map.owl#SemanticMap_rk', rk).

kb_facts:episode('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', b_1).

kb_facts:map_object('http://knowrob.org/kb/u_map.owl#MapEpisode_rk', 'http://knowrob.org/kb/u_map.owl#SemanticMap_rk', 'http://knowrob.org/kb/u_map.owl#Floor_rk', [2.0, 1.25, -0.05, 0.0, 0.0, 0.0, 1.0]).
kb_facts:map_object('http://knowrob.org/kb/u_map.owl#MapEpisode_rk', 'http://knowrob.org/kb/u_map.owl#SemanticMap_rk', 'http://knowrob.org/kb/u_map.owl#Counter_rk', [0.5, 1.0, 0.45, 0.0, 0.0, 0.0, 1.0]).
kb_facts:map_object('http://knowrob.org/kb/u_map.owl#MapEpisode_rk', 'http://knowrob.org/kb/u_map.owl#SemanticMap_rk', 'http://knowrob.org/kb/u_map.owl#Table_rk', [3.0, 1.0, 0.375, 0.0, 0.0, 0.0, 1.0]).
kb_facts:map_object('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/u_map.owl#SemanticMap_v', 'http://knowrob.org/kb/unreal_log.owl#Floor_v', [2.0, 0.0, -0.05, 0.0, 0.0, 0.0, 1.0]).
kb_facts:map_object('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/u_map.owl#SemanticMap_v', 'http://knowrob.org/kb/unreal_log.owl#Counter_v', [1.0, 0.0, 0.45, 0.0, 0.0, 0.0, 1.0]).
kb_facts:map_object('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/u_map.owl#SemanticMap_v', 'http://knowrob.org/kb/unreal_log.owl#Table_v', [3.0, 0.0, 0.36, 0.0, 0.0, 0.0, 1.0]).

kb_facts:dims('http://knowrob.org/kb/u_map.owl#Floor_rk', 4.0, 2.5, 0.1).
kb_facts:dims('http://knowrob.org/kb/u_map.owl#Counter_rk', 0.6, 1.2, 0.9).
kb_facts:dims('http://knowrob.org/kb/u_map.owl#Table_rk', 0.8, 1.2, 0.75).
kb_facts:dims('http://knowrob.org/kb/unreal_log.owl#Floor_v', 6.0, 4.0, 0.1).
kb_facts:dims('http://knowrob.org/kb/unreal_log.owl#Counter_v', 0.4, 0.8, 0.9).
kb_facts:dims('http://knowrob.org/kb/unreal_log.owl#Table_v', 1.0, 1.0, 0.72).

%   ---- Instances, events, tracks -------------------------------------------

kb_facts:inst('http://knowrob.org/kb/u_map.owl#Floor_rk', 'http://knowrob.org/kb/knowrob.owl#Floor').
kb_facts:inst('http://knowrob.org/kb/u_map.owl#Counter_rk', 'http://knowrob.org/kb/knowrob.owl#CounterTop').
kb_facts:inst('http://knowrob.org/kb/u_map.owl#Table_rk', 'http://knowrob.org/kb/knowrob.owl#DiningTable').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/knowrob.owl#UnrealExperiment').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#Floor_v', 'http://knowrob.org/kb/knowrob.owl#Floor').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#Counter_v', 'http://knowrob.org/kb/knowrob.owl#CounterTop').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#Table_v', 'http://knowrob.org/kb/knowrob.owl#DiningTable').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#Bowl_v', 'http://knowrob.org/kb/knowrob.owl#Bowl').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#Cup_v', 'http://knowrob.org/kb/knowrob.owl#Cup').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#Head_v', 'http://knowrob.org/kb/knowrob.owl#CharacterCamera').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#RightHand_v', 'http://knowrob.org/kb/knowrob.owl#RightHand').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#GraspingSomething_v1', 'http://knowrob.org/kb/knowrob.owl#GraspingSomething').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v1', 'http://knowrob.org/kb/knowrob.owl#TouchingSituation').
kb_facts:inst('http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v2', 'http://knowrob.org/kb/knowrob.owl#TouchingSituation').

kb_facts:event('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/unreal_log.owl#GraspingSomething_v1', 2.0, 4.0).
kb_facts:event('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v1', 0.0, 1.95).
kb_facts:event('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v2', 4.5, 10.0).

kb_facts:triple('http://knowrob.org/kb/unreal_log.owl#GraspingSomething_v1', 'http://knowrob.org/kb/knowrob.owl#objectActedOn', 'http://knowrob.org/kb/unreal_log.owl#Bowl_v').
kb_facts:triple('http://knowrob.org/kb/unreal_log.owl#GraspingSomething_v1', 'http://knowrob.org/kb/knowrob.owl#performedBy', 'http://knowrob.org/kb/unreal_log.owl#RightHand_v').
kb_facts:triple('http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v1', 'http://knowrob.org/kb/knowrob.owl#inContact', 'http://knowrob.org/kb/unreal_log.owl#Bowl_v').
kb_facts:triple('http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v1', 'http://knowrob.org/kb/knowrob.owl#inContact', 'http://knowrob.org/kb/unreal_log.owl#Counter_v').
kb_facts:triple('http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v2', 'http://knowrob.org/kb/knowrob.owl#inContact', 'http://knowrob.org/kb/unreal_log.owl#Bowl_v').
kb_facts:triple('http://knowrob.org/kb/unreal_log.owl#TouchingSituation_v2', 'http://knowrob.org/kb/knowrob.owl#inContact', 'http://knowrob.org/kb/unreal_log.owl#Table_v').

kb_facts:track('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/unreal_log.owl#Bowl_v', 'Bowl_v').
kb_facts:track('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/unreal_log.owl#Head_v', 'Head_v').
kb_facts:track('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1', 'http://knowrob.org/kb/unreal_log.owl#RightHand_v', 'RightHand_v').

%   ---- Pose samples (mini_poses:mini_pose/4 is multifile) ------------------

mini_poses:mini_pose(b_1, 'Bowl_v',      0.0, [1.1, 0.2, 0.935, 0.0, 0.0, 0.0, 1.0]).
mini_poses:mini_pose(b_1, 'Bowl_v',      4.5, [2.7, 0.05, 0.755, 0.0, 0.0, 0.0, 1.0]).
mini_poses:mini_pose(b_1, 'Head_v',      0.0, [1.9, 0.2, 1.6, 0.0, 0.0, 1.0, 0.0]).
mini_poses:mini_pose(b_1, 'Head_v',      3.5, [2.2, 0.1, 1.5, 0.0, 0.0, 0.0, 1.0]).
mini_poses:mini_pose(b_1, 'RightHand_v', 0.0, [1.1, 0.2, 1.1, 0.0, 0.0, 0.0, 1.0]).
