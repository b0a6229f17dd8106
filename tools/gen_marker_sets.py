# Writes data/marker-sets/*.toml (run from the repository root): each marker placed on
# huston-male-50 from its geometry, the numbers and their reasons in the notes (docs/marker-sets.md).
# Generates data/marker-sets/*.toml from Huston's geometry (huston-male-50), m.
FT=0.3048
thigh={'R':1.53*FT,'L':1.55*FT}   # hip to knee (body 13/16 origin)
shank=1.391*FT                     # knee to ankle
hip_y=0.256*FT; hip_z=-0.054*FT
lumbar=0.3375*FT; chest=0.675*FT
sh_y=0.696*FT; sh_z=0.483*FT
neck=0.658*FT; head=0.392*FT; head_top=0.666*FT
arm=0.975*FT; fore=0.975*FT
heel_x=-0.1665*FT; toe_x=0.666*FT; sole=-0.334*FT
def f(v): return "[%s]"%", ".join("%.4f"%(x+0.0) for x in v)
out=[]
def mk(name, body, pos, weight, note, aliases=None):
    out.append((name,body,pos,weight,note,aliases or []))
def write(path, desc, header, up="y", fwd="x"):
    with open(path,'w') as fh:
        fh.write(header)
        fh.write('format = "soma-marker-set/1"\n')
        fh.write('description = "%s"\n'%desc)
        fh.write('placed_on = "huston-male-50"\n')
        if up: fh.write('lab_up = "%s"\nlab_forward = "%s"\n'%(up,fwd))
        for n,b,p,w,note,al in out:
            fh.write('\n[[marker]]\nname = "%s"\nbody = "%s"\nposition = %s\n'%(n,b,f(p)))
            if w!=1: fh.write('weight = %g\n'%w)
            if al: fh.write('aliases = [%s]\n'%", ".join('"%s"'%a for a in al))
            fh.write('note = "%s"\n'%note)
    out.clear()

def pelvis(prefix_map, w_asis, w_sacr, psis=False, sacr=True):
    # ASIS and sacrum relative to the hip joint centres, by Gait2392's pelvis (whose hip joint is
    # at (-0.0707, -0.0661, +-0.0835) in its pelvis frame): ASIS 0.0907 m anterior, 0.0961 m
    # above and 0.0445 m lateral of the hip centre; the sacral marker 0.0893 m behind and 0.1061 m
    # above the hip centres' midpoint.
    for s,sg in (('R',-1),('L',1)):
        mk(prefix_map['ASIS'][s],'pelvis',(0.0907, sg*(hip_y+0.0445), hip_z+0.0961), w_asis,
           "anterior superior iliac spine: 0.0907 m ahead, 0.0961 m above, 0.0445 m lateral of the hip joint centre (Huston's, at (0, %+.4f, %.4f)), the offsets of Gait2392's pelvis"%(sg*hip_y,hip_z), prefix_map.get('ASIS_alias',{}).get(s))
    if sacr:
        mk(prefix_map['SACR'],'pelvis',(-0.0893,0.0,hip_z+0.1061), w_sacr,
           "sacrum (midway between the PSIS): 0.0893 m behind and 0.1061 m above the hip joint centres' midpoint, the offsets of Gait2392's pelvis", prefix_map.get('SACR_alias'))
    if psis:
        for s,sg in (('R',-1),('L',1)):
            mk(prefix_map['PSIS'][s],'pelvis',(-0.0893, sg*0.045, hip_z+0.1061), 1.0,
               "posterior superior iliac spine: as the sacral marker, 0.045 m to the side (Vicon: over the PSIS)")

# ---------------- gait2392
hdr="""# The marker set of OpenSim's Gait2392 / Gait2354 example pipelines (gait2392_Scale_MarkerSet.xml
# and the markers of subject01_walk1.trc), placed on Huston's 17 segments at the landmark each
# marker names, from Huston's geometry (joint centres, segment lengths, the heel and toe landmarks):
# Gait2392's own body-frame offsets cannot be copied, the segment frames differ. Each marker's
# note says how it was placed. Weights: OpenSim's subject01_Setup_IK.xml, read by hand
# (ASIS, V.Sacral, heels and toe tips 10; Acromia 0.5; Top.Head 0.1; the rest 1); markers that
# setup does not list (arms, temples, knee and ankle epicondyles of the static trial) weigh 1.
# Written by tools/gen_marker_sets.py from the numbers in the notes; docs/marker-sets.md.
"""
pelvis({'ASIS':{'R':'R.ASIS','L':'L.ASIS'},'SACR':'V.Sacral'},10,10)
sternum_z=0.047
mk('Sternum','thoracic',(0.04,0,sternum_z),1,"sternum: 0.04 m ahead of the hip joint centres' plane, 0.14 m below the acromia (Gait2392's torso: 0.30 m above its lumbar joint, 0.14 m below its acromia)")
for s,sg in (('R',-1),('L',1)):
    mk(s+'.Acromium','thoracic',(0,sg*sh_y,sh_z+0.04),0.5,"acromion: 0.04 m above the shoulder joint centre (Huston's, at (0, %+.4f, %.4f) in the chest)"%(sg*sh_y,sh_z))
mk('Top.Head','upper_neck',(0,0,head_top),0.1,"vertex: Huston's head_top landmark")
for s,sg in (('R',-1),('L',1)):
    mk(s+'.Temple','upper_neck',(0.07,sg*0.07,0.10),1,"temple: 0.07 m ahead, 0.07 m lateral, 0.10 m above the upper neck joint (estimate; not in OpenSim's IK setup)")
for s,sg in (('R',-1),('L',1)):
    j={'R':'right','L':'left'}[s]
    L=thigh[s]
    # Gait2392's femur: knee at 0.404 m; cluster at 0.20, 0.25, 0.30 m down its femur.
    for n,x,fr,lat in (('Thigh.Upper',0.018,0.2/0.404,0.064),('Thigh.Front',0.08,0.25/0.404,0.0047),('Thigh.Rear',0.01,0.30/0.404,0.06)):
        mk(s+'.'+n,j+'_hip',(x,sg*lat,-fr*L),1,"thigh cluster: %.3f of the hip-to-knee length down (Gait2392's femur: %.2f of 0.404 m), %.4f m ahead and %.4f m lateral of the femur's axis, as Gait2392"%(fr,fr*0.404,x,lat))
    for n,sd in (('Knee.Lat',1),('Knee.Med',-1)):
        mk(s+'.'+n,j+'_hip',(0,sg*sd*0.05,-L),1,"femoral epicondyle: at the knee joint centre's height, 0.05 m %s (Gait2392: 0.05 m); static trial only"%('lateral' if sd>0 else 'medial'))
    for n,x,fr,lat in (('Shank.Upper',0.005,0.065/0.43,0.05),('Shank.Front',0.05,0.08/0.43,0.0),('Shank.Rear',0.02 if s=='R' else -0.02,0.13/0.43,0.05)):
        mk(s+'.'+n,j+'_knee',(x,sg*lat,-fr*shank),1,"shank cluster: %.3f of the knee-to-ankle length down (Gait2392's tibia: %.3f of 0.43 m), %.3f m ahead and %.3f m lateral, as Gait2392"%(fr,fr*0.43,x,lat))
    mk(s+'.Ankle.Lat',j+'_knee',(-0.005,sg*0.053,-0.41/0.43*shank),1,"lateral malleolus: 0.953 of the knee-to-ankle length down, 0.053 m lateral (Gait2392's tibia); static trial only")
    mk(s+'.Ankle.Med',j+'_knee',(0.006,-sg*0.038,-0.3888/0.43*shank),1,"medial malleolus: 0.904 of the knee-to-ankle length down, 0.038 m medial (Gait2392's tibia); static trial only")
    # Foot: heel marker 0.015 m behind Huston's heel landmark; toe tip at the toe landmark; the
    # rest by their fraction of Gait2392's heel-to-toe-tip distance (0.28 m in its calcn),
    # heights above the sole as in Gait2392 (its calcn origin 0.04 m above the floor).
    hx=heel_x-0.015; tx=toe_x; Lf=tx-hx
    # (lateral in Gait2392's right calcn is +z; in soma's right foot it is -y)
    def foot2(n,xc,yc,zc,w,what):
        fr=(xc+0.02)/0.28
        lat=zc  # + lateral for both sides (left values given mirrored below)
        mk(s+'.'+n,j+'_ankle',(hx+fr*Lf, sg*lat, sole+0.04+yc),w,
           "%s: %.3f of the way from the heel marker to the toe tip (Gait2392's calcn: x = %.3f of -0.02 to 0.26 m), %.3f m above the sole, %.3f m %s, as Gait2392"%(what,fr,xc,0.04+yc,abs(lat),'lateral' if lat>0 else 'medial'))
    mk(s+'.Heel',j+'_ankle',(hx,0,sole+0.04+0.02),10,"calcaneus, back of the heel: 0.015 m behind Huston's heel landmark (%s), 0.06 m above the sole (Gait2392's heel marker is 0.02 m above its calcn origin)"%f((heel_x,0,sole)))
    foot2('Midfoot.Sup',0.13,0.03,-0.03,1,'top of the midfoot')
    foot2('Midfoot.Lat',0.10,0.02,0.04,1,'lateral midfoot')
    foot2('Toe.Lat',0.19,0.0,0.065,1,'fifth metatarsal head')
    foot2('Toe.Med',0.19,0.005,-0.04,1,'first metatarsal head')
    mk(s+'.Toe.Tip',j+'_ankle',(tx,0,sole+0.04+0.005),10,"toe tip: at Huston's toe landmark (%s), 0.045 m above the sole (Gait2392: 0.005 m above its calcn origin)"%f((toe_x,0,sole)))
for s,sg in (('R',-1),('L',1)):
    j={'R':'right','L':'left'}[s]
    mk(s+'.Bicep',j+'_shoulder',(0.04,0,-0.5*arm),1,"biceps: half-way down the upper arm, 0.04 m ahead of its axis (estimate; not in OpenSim's IK setup)")
    mk(s+'.Elbow',j+'_shoulder',(0,sg*0.035,-arm),1,"lateral humeral epicondyle: at the elbow joint centre, 0.035 m lateral (estimate; not in OpenSim's IK setup)")
    mk(s+'.Wrist.Lat',j+'_elbow',(0.025,0,-fore),1,"radial styloid: at the wrist joint centre, 0.025 m ahead (the thumb side, palms facing the thighs in soma's reference posture; estimate; not in OpenSim's IK setup)")
    mk(s+'.Wrist.Med',j+'_elbow',(-0.025,0,-fore),1,"ulnar styloid: at the wrist joint centre, 0.025 m behind (estimate; not in OpenSim's IK setup)")
write('data/marker-sets/gait2392.toml',"OpenSim's Gait2392/Gait2354 example pipeline markers (subject01), placed on Huston's segments",hdr)

# ---------------- Plug-in Gait
def pig(full):
    pelvis({'ASIS':{'R':'RASI','L':'LASI'},'SACR':'SACR','PSIS':{'R':'RPSI','L':'LPSI'}},1,1,psis=True,sacr=True)
    for s,sg in (('R',-1),('L',1)):
        j={'R':'right','L':'left'}[s]
        L=thigh[s]
        mk(s+'THI',j+'_hip',(0,sg*0.07,-2*L/3),1,"thigh: on the lower lateral third of the thigh (Vicon), two thirds of the way from the hip to the knee joint centre, 0.07 m lateral of the femur's axis")
        mk(s+'KNE',j+'_hip',(0,sg*0.05,-L),1,"lateral femoral epicondyle: at the knee joint centre's height, 0.05 m lateral")
        mk(s+'TIB',j+'_knee',(0,sg*0.05,-2*shank/3),1,"tibia: on the lower lateral third of the shank (Vicon), two thirds of the way from the knee to the ankle joint centre, 0.05 m lateral")
        mk(s+'ANK',j+'_knee',(0,sg*0.035,-shank),1,"lateral malleolus: at the ankle joint centre, 0.035 m lateral")
        mk(s+'HEE',j+'_ankle',(heel_x-0.015,0,sole+0.045),1,"calcaneus: 0.015 m behind Huston's heel landmark, at the height of the toe marker above the sole (0.045 m; Vicon: same height above the plantar surface as the toe marker)")
        mk(s+'TOE',j+'_ankle',(heel_x+0.75*(toe_x-heel_x),0,sole+0.045),1,"second metatarsal head, on the dorsum: three quarters of the way from Huston's heel landmark to its toe landmark, 0.045 m above the sole")
    if not full: return
    mk('C7','lower_neck',(-0.06,0,0),1,"spinous process of C7: 0.06 m behind the lower neck joint (the base of Huston's neck)")
    mk('T10','lumbar',(-0.10,0,0.8*chest),1,"spinous process of T10: 0.10 m behind the lumbar-chest axis, 0.8 of the way from the lumbar to the thoracic joint")
    mk('CLAV','thoracic',(0.07,0,0.19),1,"jugular notch (top of the sternum): 0.07 m ahead, 0.19 m above the thoracic joint (just below the neck's base at %.4f m)"%neck)
    mk('STRN','thoracic',(0.10,0,0.02),1,"xiphoid process: 0.10 m ahead, 0.02 m above the thoracic joint")
    mk('RBAK','thoracic',(-0.10,-0.08,0.10),1,"right scapula (asymmetry marker, anywhere over the right scapula): 0.10 m behind, 0.08 m to the right, 0.10 m above the thoracic joint")
    for s,sg in (('R',-1),('L',1)):
        j={'R':'right','L':'left'}[s]
        mk(s+'SHO','thoracic',(0,sg*sh_y,sh_z+0.04),1,"acromio-clavicular joint: 0.04 m above Huston's shoulder joint centre")
        fu = 1/3 if s=='L' else 2/3
        mk(s+'UPA',j+'_shoulder',(0,sg*0.04,-fu*arm),1,"upper arm: on the %s lateral third (Vicon: LUPA upper, RUPA lower, asymmetric), %s of the way from the shoulder to the elbow joint centre, 0.04 m lateral"%('upper' if s=='L' else 'lower', '1/3' if s=='L' else '2/3'))
        mk(s+'ELB',j+'_shoulder',(0,sg*0.035,-arm),1,"lateral humeral epicondyle: at the elbow joint centre, 0.035 m lateral")
        ff = 2/3 if s=='L' else 1/3
        mk(s+'FRM',j+'_elbow',(0,sg*0.035,-ff*fore),1,"forearm: on the %s lateral third (Vicon: LFRM lower, RFRM upper, asymmetric), %s of the way from the elbow to the wrist joint centre, 0.035 m lateral"%('lower' if s=='L' else 'upper', '2/3' if s=='L' else '1/3'))
        mk(s+'WRA',j+'_elbow',(0.025,0,-fore),1,"wrist bar, thumb side (radial styloid): at the wrist joint centre, 0.025 m ahead (palms facing the thighs in soma's reference posture)")
        mk(s+'WRB',j+'_elbow',(-0.025,0,-fore),1,"wrist bar, pinkie side (ulnar styloid): at the wrist joint centre, 0.025 m behind")
        mk(s+'FIN',j+'_wrist',(0,sg*0.015,-0.09),1,"just proximal to the middle knuckle, on the back of the hand: 0.09 m from the wrist joint centre (about half of the 0.1725 m to Huston's fingertip landmark), 0.015 m out on the dorsum (lateral, palms facing the thighs)")
        mk(s+'FHD','upper_neck',(0.09,sg*0.05,0.12),1,"front head, at the temple (Vicon): 0.09 m ahead, 0.05 m lateral, 0.12 m above the upper neck joint (Vicon: the four head markers define the head's transverse plane)")
        mk(s+'BHD','upper_neck',(-0.09,sg*0.05,0.12),1,"back head, level with the front head marker: 0.09 m behind, 0.05 m lateral, 0.12 m above the upper neck joint")
hdr_pig="""# Vicon Plug-in Gait, %s: the marker names of Vicon's Plug-in Gait model, placed on
# Huston's 17 segments at the landmarks Vicon's Plug-in Gait reference guide gives for them, from
# Huston's geometry (joint centres, segment lengths, the heel, toe, fingertip and head-top
# landmarks). Each marker's note says how it was placed. Weights 1. C3D files from Vicon Nexus
# are usually Z up, X or Y forward: --lab-up z --lab-forward x (or y).
# Written by tools/gen_marker_sets.py from the numbers in the notes; docs/marker-sets.md.
"""
pig(False); write('data/marker-sets/plug-in-gait-lower.toml',"Vicon Plug-in Gait, lower body (17 markers), placed on Huston's segments",hdr_pig%"lower body",None,None)
pig(True); write('data/marker-sets/plug-in-gait-full.toml',"Vicon Plug-in Gait, full body (40 markers), placed on Huston's segments",hdr_pig%"full body",None,None)
